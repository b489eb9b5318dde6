// The Live source "WebSocket": each message is one or more lines (CSV
// with its header first, or JSON objects; docs/READINGS.md, "Following a
// stream"). A socket that closes before the line `end` is a disconnect.

/** A source reading `url`; `start(sink)` resolves once the socket is open. */
export function socketSource(url) {
  return {
    label: `the WebSocket ${url}`,
    silence: 'the socket is open but sends nothing',
    start(sink) {
      return new Promise((resolve, reject) => {
        let ws;
        try {
          ws = new WebSocket(url);
        } catch (e) {
          reject(new Error(`${url} is not a WebSocket URL (ws://host:port/path or wss://…): ${e.message}`));
          return;
        }
        let open = false;
        let stopped = false;
        ws.onopen = () => {
          open = true;
          resolve({
            stop() {
              stopped = true;
              ws.close();
            },
          });
        };
        ws.onmessage = ({ data }) => {
          if (typeof data !== 'string') return; // binary frames are not lines
          sink.text(data.endsWith('\n') ? data : `${data}\n`);
        };
        ws.onclose = ({ code, reason }) => {
          if (!open) reject(new Error(`Could not connect to ${url} (the socket closed with code ${code})`));
          else if (!stopped) sink.ended(`The socket ${url} closed (code ${code}${reason ? `: ${reason}` : ''}).`);
        };
      });
    },
  };
}
