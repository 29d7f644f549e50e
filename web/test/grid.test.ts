import { describe, expect, it } from "vitest";
import { barBeatAt, changeFromBar, dragBeat, effectiveReference, FAST_BEAT_BPM, gridBeats, gridFromBeats, maybeDoubled, meterOf, metersFromSections, nudge, parseMeter, scaleTempo, setFirstDownbeat, signatureOf, steadyGrid, tapTempo, type GridMap } from "../src/timeline/grid";
import { rhythmTargets } from "../src/timeline/audio-ref";
import { gridTargets } from "../src/timeline/musical";

const close = (a: number[], b: number[], tol = 1e-6): void => {
  expect(a.length).toBe(b.length);
  a.forEach((x, i) => expect(Math.abs(x - b[i]!)).toBeLessThan(tol));
};

describe("the beat grid", () => {
  const twoSegments: GridMap = {
    source: "manual",
    segments: [
      { start_s: 1.0, tempo_bpm: 120, beats_per_bar: 4, beat_unit: 4, subdivision: 2 },
      { start_s: 9.0, tempo_bpm: 90, beats_per_bar: 3, beat_unit: 4, subdivision: 2 },
    ],
    anchors: [],
  };

  it("makes the same beats as proto's grid: a pickup, then a tempo and meter change from a bar", () => {
    const b = gridBeats(twoSegments, 14);
    expect(b.beatsS[0]).toBeCloseTo(0);
    expect(b.positions.slice(0, 3)).toEqual([3, 4, 1]);
    const downs = b.beatsS.filter((_, i) => b.positions[i] === 1);
    close(downs, [1, 3, 5, 7, 9, 11, 13]);
    expect(b.bars[b.beatsS.findIndex((t) => Math.abs(t - 9) < 1e-9)]).toBe(5);
  });

  it("nudges, moves bar 1 and changes tempo and meter from the bar at a time", () => {
    const g = steadyGrid(1.0, 120, 4);
    expect(gridBeats(nudge(g, 0.01), 4).beatsS.filter((t) => t > 0.9)[0]).toBeCloseTo(1.01);
    const moved = setFirstDownbeat(g, 10, 2.25);
    const m = gridBeats(moved, 10);
    expect(m.beatsS[m.positions.indexOf(1)]).toBeCloseTo(0.25); // the grid is periodic: bar 1 moved, pickup follows
    expect(m.beatsS.some((t) => Math.abs(t - 2.25) < 1e-9)).toBe(true);
    const changed = changeFromBar(g, 20, 5.2, 90, 3);
    const c = gridBeats(changed, 20);
    close(c.beatsS.filter((t) => t >= 5 && t < 9.1), [5, 5 + 2 / 3, 5 + 4 / 3, 7, 7 + 2 / 3, 7 + 4 / 3, 9]);
    expect(c.positions[c.beatsS.findIndex((t) => Math.abs(t - 7) < 1e-9)]).toBe(1);
  });

  it("a dragged beat warps its neighbours and leaves the grid a bar away", () => {
    const g = steadyGrid(0.5, 120, 4);
    const d = gridBeats(dragBeat(g, 10, 2.5, 2.6), 10);
    const at = (t: number): boolean => d.beatsS.some((x) => Math.abs(x - t) < 1e-6);
    expect(at(2.6)).toBe(true);
    expect(at(0.5)).toBe(true); // four beats before: pinned
    expect(at(4.5)).toBe(true); // four beats after: pinned
    expect(at(2.5)).toBe(false);
  });

  it("halves and doubles a tracked grid in one step, bar 1 kept", () => {
    // Tracked in eighths at 200 BPM, four to the bar: the score's beat is every other one.
    const beats = Array.from({ length: 33 }, (_, k) => 1.0 + 0.3 * k + (k % 3 === 0 ? 0.004 : 0));
    const pos = beats.map((_, k) => (k % 4) + 1);
    const tracked = gridFromBeats(beats, pos, beats.map(() => 4));
    const half = gridBeats(scaleTempo(tracked, 0.5)!, 11);
    const kept = half.beatsS.filter((t) => t >= 1.0 - 1e-9);
    close(kept, beats.filter((_, k) => k % 2 === 0), 1e-6);
    const downs = half.beatsS.filter((_, i) => half.positions[i] === 1);
    close(downs.filter((t) => t >= 1.0 - 1e-9), beats.filter((_, k) => k % 8 === 0), 1e-6);
    const back = gridBeats(scaleTempo(scaleTempo(tracked, 0.5)!, 2)!, 11);
    close(back.beatsS.filter((t) => t >= 1.0 - 1e-9 && t <= beats.at(-1)! + 1e-9), beats.map((t, k) => (k % 2 === 0 ? t : (beats[k - 1]! + beats[k + 1]!) / 2)), 1e-6);
  });

  it("refuses a half or double time past the grid's tempo range", () => {
    expect(scaleTempo(steadyGrid(0, 300, 4), 2)).toBeNull();
    expect(scaleTempo(steadyGrid(0, 18, 4), 0.5)).toBeNull();
    expect(scaleTempo(steadyGrid(0, 200, 4), 2)!.segments[0]!.tempo_bpm).toBe(400);
  });

  it("round-trips tracked beats", () => {
    const beats = [0.3, 0.8, 1.31, 1.8, 2.32, 2.8, 3.29, 3.8];
    const pos = [3, 1, 2, 3, 1, 2, 3, 1];
    const g = gridFromBeats(beats, pos, beats.map(() => 3));
    const made = gridBeats(g, 3.8 + 1e-9);
    const inside = made.beatsS.map((t, i) => [t, i] as const).filter(([t]) => t >= 0.3 - 1e-9);
    close(inside.map(([t]) => t), beats, 1e-6);
    expect(inside.map(([, i]) => made.positions[i])).toEqual(pos);
  });

  it("taps a tempo and tells bar and beat", () => {
    expect(tapTempo([0, 500])).toBeNull();
    expect(tapTempo([0, 500, 1000, 1510, 2000])).toBeCloseTo(120, 0);
    const made = gridBeats(steadyGrid(1, 120, 4), 10);
    expect(barBeatAt(made, 3.1)).toEqual({ bar: 2, beat: 1 });
    expect(barBeatAt(made, 0.2)).toEqual({ bar: 0, beat: 3 }); // the pickup before bar 1
  });

  it("reads a time signature as the MIDI import does: compound meters beat in dotted notes of three", () => {
    expect(parseMeter("6/8")).toEqual({ beatsPerBar: 2, beatUnit: 8, subdivision: 3 });
    expect(parseMeter("12/8")).toEqual({ beatsPerBar: 4, beatUnit: 8, subdivision: 3 });
    expect(parseMeter(" 3 ")).toEqual({ beatsPerBar: 3, beatUnit: 4, subdivision: 2 });
    expect(parseMeter("3/8")).toEqual({ beatsPerBar: 3, beatUnit: 8, subdivision: 2 });
    expect(parseMeter("7/8")).toEqual({ beatsPerBar: 7, beatUnit: 8, subdivision: 2 });
    expect(parseMeter("6/4")).toEqual({ beatsPerBar: 6, beatUnit: 4, subdivision: 2 });
    for (const bad of ["", "0", "4/3", "4/0", "x/4", "33/4", "-3/4", "3.5/4", "4/4/4"]) expect(parseMeter(bad)).toBeNull();
    expect(meterOf(96, 8)).toEqual({ beatsPerBar: 32, beatUnit: 8, subdivision: 3 });
    expect(meterOf(99, 8)).toBeNull();
    for (const sig of ["2/4", "3/4", "5/4", "6/8", "7/8", "9/8", "12/16"]) expect(signatureOf(parseMeter(sig)!)).toBe(sig);
  });

  it("a 6/8 from a bar on keeps its notation, and a ½-beat snap splits its beats in three", () => {
    const g = changeFromBar(steadyGrid(1.0, 120, 4), 20, 5.2, 60, parseMeter("6/8")!);
    expect(g.segments.at(-1)).toMatchObject({ start_s: 5, tempo_bpm: 60, beats_per_bar: 2, beat_unit: 8, subdivision: 3 });
    const doc = { duration_s: 20, audio: { audio_id: "a", duration_s: 20, offset_s: 0, grid: g } } as never;
    const analysis = { levels: [], beatsS: [], barsS: [], positions: [], beatsPerBar: [], bars: [], steady: true, tempoBpm: 120, onsetsS: [], sectionsS: [], bands: [], bandRateHz: 1 };
    const ref = effectiveReference(doc, analysis)!;
    const at = ref.beatsS.findIndex((t) => Math.abs(t - 6) < 1e-9);
    expect(signatureOf(ref.meters![at]!)).toBe("6/8");
    expect(ref.positions[at]).toBe(2);
    const halves = gridTargets("1/2", rhythmTargets(ref)).map((t) => t.tS);
    const has = (t: number): boolean => halves.some((x) => Math.abs(x - t) < 1e-9);
    expect(has(6 + 1 / 3) && has(6 + 2 / 3)).toBe(true); // eighths of a dotted-quarter beat
    expect(has(6.5)).toBe(false);
    expect(has(3.25)).toBe(true); // the 4/4 bars before still split in two
    const quarters = gridTargets("1/4", rhythmTargets(ref)).map((t) => t.tS);
    expect(quarters.some((x) => Math.abs(x - (6 + 1 / 6)) < 1e-9)).toBe(true); // sixteenths
  });

  it("an analysis whose beats divide in three reads as 6/8, and the grid made from it keeps that", () => {
    const beats = Array.from({ length: 24 }, (_, k) => 0.5 + 0.6 * k);
    const pos = beats.map((_, k) => (k % 2) + 1);
    const bpb = beats.map(() => 2);
    const meters = metersFromSections(beats, bpb, [
      { start_s: 0, end_s: 8.9, subdivision: 3 },
      { start_s: 8.9, end_s: 20, subdivision: 2 },
    ]);
    expect(signatureOf(meters[0]!)).toBe("6/8");
    expect(signatureOf(meters.at(-1)!)).toBe("2/4");
    expect(metersFromSections(beats, bpb, []).every((m) => m.subdivision === 2)).toBe(true); // an older analysis
    const g = gridFromBeats(beats, pos, bpb, "analysis", meters);
    expect(g.segments.map((s) => [s.beats_per_bar, s.beat_unit, s.subdivision])).toEqual([
      [2, 8, 3],
      [2, 4, 2],
    ]);
    expect(g.segments[1]!.start_s).toBeCloseTo(beats[14]!); // the first downbeat of the second section
    const made = gridBeats(g, 15);
    close(made.beatsS.filter((t) => t >= 0.5 - 1e-9 && t <= beats.at(-1)! + 1e-9), beats, 1e-6);
  });

  it("points at ½ tempo only for the analysis' own grid at a fast tempo", () => {
    expect(maybeDoubled(FAST_BEAT_BPM + 60, false)).toBe(true);
    expect(maybeDoubled(FAST_BEAT_BPM, false)).toBe(true);
    expect(maybeDoubled(FAST_BEAT_BPM - 1, false)).toBe(false);
    expect(maybeDoubled(224, true)).toBe(false); // the artist set this grid: their call stands
  });
});
