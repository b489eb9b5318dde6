// A WebSocket server for the Live source's test and benchmark
// (tests/browser/live.test.mjs, scripts/bench-live-page.mjs): RFC 6455 by
// hand, the handshake and unmasked text frames from the server, which is
// all a page reading lines needs (the page's own frames are not read).
import { createServer } from 'node:http';
import { createHash } from 'node:crypto';

const GUID = '258EAFA5-E914-47DA-95CA-C5AB0DC85B11';

/** Calls `onSocket({send(text), close()})` for each connection; resolves {url, stop}. */
export function socketServer(onSocket) {
  const server = createServer((_req, res) => res.writeHead(426).end());
  server.on('upgrade', (req, socket) => {
    const accept = createHash('sha1').update(`${req.headers['sec-websocket-key']}${GUID}`).digest('base64');
    socket.write(`HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: ${accept}\r\n\r\n`);
    socket.on('error', () => {});
    socket.on('data', () => {});
    const frame = (opcode, payload) => {
      const n = payload.length;
      let head;
      if (n < 126) head = Buffer.from([0x80 | opcode, n]);
      else if (n < 65536) head = Buffer.from([0x80 | opcode, 126, n >> 8, n & 255]);
      else {
        head = Buffer.alloc(10);
        head[0] = 0x80 | opcode;
        head[1] = 127;
        head.writeBigUInt64BE(BigInt(n), 2);
      }
      if (!socket.destroyed) socket.write(Buffer.concat([head, payload]));
    };
    onSocket({
      send: (text) => frame(0x1, Buffer.from(text)),
      close: () => {
        frame(0x8, Buffer.from([0x03, 0xe8]));
        socket.end();
      },
    });
  });
  return new Promise((resolve) =>
    server.listen(0, '127.0.0.1', () =>
      resolve({
        url: `ws://127.0.0.1:${server.address().port}`,
        stop: () => {
          server.closeAllConnections?.();
          server.close();
        },
      }),
    ),
  );
}
