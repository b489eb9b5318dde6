// The Live source "Serial port" (Web Serial, Chromium on a computer): the
// rig's CSV lines at a baud rate (docs/READINGS.md, "An example rig").
// requestPort needs the user's click, so start() runs from the Start button.

/** Why Web Serial cannot be used here, or null when it can. */
export function serialUnavailable() {
  if (!window.isSecureContext) return 'Web Serial needs a secure page (https or localhost).';
  if (!('serial' in navigator)) return 'This browser has no Web Serial (it is in Chromium-based browsers on a computer: Chrome, Edge, Opera).';
  return null;
}

/** A source reading a port the user picks, at `baudRate`. */
export function serialSource(baudRate) {
  return {
    label: `the serial port at ${baudRate} baud`,
    silence: 'the port is open but the rig sends nothing',
    async start(sink) {
      const why = serialUnavailable();
      if (why) throw new Error(why);
      const port = await navigator.serial.requestPort();
      await port.open({ baudRate });
      const decoder = new TextDecoderStream();
      const closed = port.readable.pipeTo(decoder.writable).catch(() => {});
      const reader = decoder.readable.getReader();
      let stopped = false;
      (async () => {
        try {
          for (;;) {
            const { value, done } = await reader.read();
            if (done) break;
            sink.text(value);
          }
        } catch {
          /* the device was unplugged: said below */
        }
        if (!stopped) sink.ended('The serial port closed (the device was unplugged or reset).');
      })();
      return {
        async stop() {
          stopped = true;
          await reader.cancel().catch(() => {});
          await closed;
          await port.close().catch(() => {});
        },
      };
    },
  };
}
