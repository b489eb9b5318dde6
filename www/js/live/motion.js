// The Live source "This device's motion sensors": the phone or tablet lying
// on one bar of the linkage, screen up, its x axis (the screen's width)
// along the bar from its `from` point, as the bar's gyroscope and
// accelerometers (docs/PLAYGROUND.md, "The Live source"):
//   gyroscope on the bar      <- rotationRate.alpha (deg/s, about the axis normal to the screen) in rad/s
//   accelerometer on the bar  <- accelerationIncludingGravity (or acceleration, for gravity: false)
//                                along its axis: x cos(axisAngle) + y sin(axisAngle), m/s^2
// Other sensors of the scenario read nothing (empty cells).

const DEG = Math.PI / 180;

/** The bars that have a gyroscope or an accelerometer in `specs` (the scenario's sensor list). */
export function motionBars(specs) {
  return [...new Set(specs.filter((s) => s.kind === 'gyroscope' || s.kind === 'accelerometer').map((s) => s.bar))];
}

/** Each sensor's reading from a DeviceMotionEvent, or null where the device does not give it. */
export function motionReadings(specs, bar, e) {
  return specs.map((s) => {
    if (s.bar !== bar) return null;
    if (s.kind === 'gyroscope') {
      const alpha = e.rotationRate?.alpha;
      return Number.isFinite(alpha) ? alpha * DEG : null;
    }
    if (s.kind === 'accelerometer') {
      const a = s.gravity === false ? e.acceleration : e.accelerationIncludingGravity;
      if (!Number.isFinite(a?.x) || !Number.isFinite(a?.y)) return null;
      return a.x * Math.cos(s.axisAngle) + a.y * Math.sin(s.axisAngle);
    }
    return null;
  });
}

/** Why the motion sensors cannot be used here, or null. */
export function motionUnavailable() {
  if (typeof DeviceMotionEvent === 'undefined') return 'This browser gives no motion sensors (DeviceMotionEvent).';
  if (!window.isSecureContext) return 'The motion sensors need a secure page (https or localhost).';
  return null;
}

/** A source of the device's motion as the sensors of `bar` (specs: the scenario's sensor list, dt its step). */
export function motionSource(specs, bar, dt) {
  return {
    label: `this device's motion sensors on the ${bar}`,
    silence: 'the motion sensors stopped (a device without them, a page in the background, or no permission)',
    async start(sink) {
      const why = motionUnavailable();
      if (why) throw new Error(why);
      // iOS asks the user, from the Start click.
      if (typeof DeviceMotionEvent.requestPermission === 'function') {
        const answer = await DeviceMotionEvent.requestPermission();
        if (answer !== 'granted') throw new Error('The motion sensors were not allowed (the browser asked and the answer was no)');
      }
      sink.line(['t', ...specs.map((_, j) => `reading.${j}`)].join(','));
      let first = null;
      const onMotion = (e) => {
        const values = motionReadings(specs, bar, e);
        // An event without data (a browser without the sensors sends one) is no reading.
        if (values.every((v) => v === null)) return;
        first ??= e.timeStamp;
        // The first reading at one step: t = 0 is the observer's initial state.
        const t = dt + (e.timeStamp - first) / 1000;
        sink.line([t, ...values.map((v) => (v === null ? '' : v))].join(','));
      };
      window.addEventListener('devicemotion', onMotion);
      return { stop: () => window.removeEventListener('devicemotion', onMotion) };
    },
  };
}
