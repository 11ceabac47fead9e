// When the preview pane asks the server for a frame: one request in
// flight at a time; a change while one is in flight asks again once it is
// answered (only the latest state matters); while playing, each answer is
// followed by the next frame at the time that has passed.

export interface LoopInputs<F> {
  /** Asks the server for the frame at time `t` (seconds). */
  request: (t: number) => Promise<F>;
  /** Hands a frame to the pane. */
  show: (f: F) => void;
  /** Milliseconds, monotonic. */
  now: () => number;
  /** A failed request (the pane keeps its picture). */
  failed?: (e: unknown) => void;
}

export class FrameLoop<F> {
  private inFlight = false;
  private disposed = false;
  private again = false;
  private playing = true;
  /** Scene time at `since` (ms). */
  private base = 0;
  private since: number;

  constructor(private readonly io: LoopInputs<F>) {
    this.since = io.now();
  }

  /** The scene time now. */
  time(): number {
    return this.playing ? this.base + (this.io.now() - this.since) / 1000 : this.base;
  }

  play(on: boolean): void {
    this.base = this.time();
    this.since = this.io.now();
    this.playing = on;
    this.changed();
  }

  seek(t: number): void {
    this.base = t;
    this.since = this.io.now();
    this.changed();
  }

  isPlaying(): boolean {
    return this.playing;
  }

  /** Something the frame depends on changed (text, a value, the time). */
  changed(): void {
    if (this.disposed) return;
    if (this.inFlight) {
      this.again = true;
      return;
    }
    this.inFlight = true;
    this.again = false;
    this.io
      .request(this.time())
      .then((f) => this.io.show(f), (e) => this.io.failed?.(e))
      .finally(() => {
        this.inFlight = false;
        if (this.again || this.playing) this.changed();
      });
  }

  /** Stops asking (the pane closed). */
  dispose(): void {
    this.disposed = true;
    this.playing = false;
  }
}
