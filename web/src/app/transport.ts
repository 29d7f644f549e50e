/** The transport: one show clock for the timeline, the 3D preview and the audio. While playing, time comes
 *  from the audio element when there is audio (so picture follows sound), else from the frame clock. */

export interface Loop {
  startS: number;
  endS: number;
}

export class Transport {
  playheadS = 0;
  playing = false;
  loop: Loop | null = null;
  private startedAtS = 0;
  private wallStartMs = 0;
  private audioEl: HTMLAudioElement | null = null;
  private offsetS = 0;

  constructor(
    private durationS: number,
    private readonly now: () => number = () => performance.now(),
  ) {}

  setDuration(s: number): void {
    this.durationS = s;
    this.playheadS = Math.min(this.playheadS, s);
  }

  /** Audio whose track time 0 is at show time `offsetS`. */
  setAudio(el: HTMLAudioElement | null, offsetS: number): void {
    this.audioEl = el;
    this.offsetS = offsetS;
  }

  seek(tS: number): void {
    this.playheadS = Math.min(Math.max(0, tS), this.durationS);
    if (this.playing) {
      this.wallStartMs = this.now();
      this.startedAtS = this.playheadS;
      this.syncAudio();
    }
  }

  /** Space: play from the playhead, or stop and go back to where playback started. */
  toggle(): void {
    if (this.playing) this.stop(true);
    else this.play();
  }

  play(): void {
    if (this.loop && (this.playheadS < this.loop.startS || this.playheadS >= this.loop.endS)) this.playheadS = this.loop.startS;
    this.playing = true;
    this.startedAtS = this.playheadS;
    this.wallStartMs = this.now();
    this.returnToS = this.playheadS;
    this.syncAudio();
    void this.audioEl?.play().catch(() => undefined);
  }

  private returnToS = 0;

  stop(returnToStart: boolean): void {
    this.playing = false;
    this.audioEl?.pause();
    if (returnToStart) this.playheadS = this.returnToS;
  }

  /** Advance the clock; call once per frame. */
  tick(): number {
    if (!this.playing) return this.playheadS;
    const audio = this.audioEl;
    const fromAudio = audio && !audio.paused && audio.readyState >= 2 ? audio.currentTime + this.offsetS : null;
    let t = fromAudio ?? this.startedAtS + (this.now() - this.wallStartMs) / 1000;
    if (this.loop && t >= this.loop.endS) {
      t = this.loop.startS;
      this.seek(t);
    } else if (t >= this.durationS) {
      t = this.durationS;
      this.stop(false);
    }
    this.playheadS = t;
    return t;
  }

  private syncAudio(): void {
    const a = this.audioEl;
    if (!a) return;
    const track = this.playheadS - this.offsetS;
    if (track >= 0 && Number.isFinite(a.duration) ? track <= a.duration : track >= 0) a.currentTime = Math.max(0, track);
  }
}
