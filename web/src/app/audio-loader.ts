/** The audio reference for the timeline, from the audio service: the waveform pyramid (never decoded in
 *  the browser), beats, bars, onsets, sections and a few band-energy lanes. */

import { api, ok } from "../api/client";
import { decodeBase64 } from "../preview/buffer";
import type { AudioReference, WaveLevel } from "../timeline/audio-ref";
import { metersFromSections } from "../timeline/grid";

const LANES = ["band_bass", "band_midrange", "band_presence"];

/** Bar numbers from positions: bar 1 is the first beat at position 1; a pickup is bar 0. */
export function barNumbers(positions: readonly number[]): number[] {
  let bar = 0;
  return positions.map((p) => (p === 1 ? ++bar : bar));
}

export async function loadAudioReference(audioId: string): Promise<AudioReference> {
  const path = { audio_id: audioId };
  const [first, beats, onsets, sections] = await Promise.all([
    api.audio.GET("/v1/audio/{audio_id}/waveform", { params: { path, query: { level: 0 } } }).then(ok),
    api.audio.GET("/v1/audio/{audio_id}/beats", { params: { path } }).then(ok),
    api.audio.GET("/v1/audio/{audio_id}/onsets", { params: { path } }).then(ok),
    api.audio.GET("/v1/audio/{audio_id}/sections", { params: { path } }).then(ok),
  ]);
  const rest = await Promise.all(
    Array.from({ length: first.levels - 1 }, (_, i) =>
      api.audio.GET("/v1/audio/{audio_id}/waveform", { params: { path, query: { level: i + 1 } } }).then(ok),
    ),
  );
  const levels: WaveLevel[] = [first, ...rest].map((l) => ({ bucketS: l.bucket_s, min: Float32Array.from(l.min), max: Float32Array.from(l.max) }));
  const bpb = beats.beats_per_bar?.length === beats.beats_s.length ? beats.beats_per_bar : beats.beats_s.map(() => 4);
  const ref: AudioReference = {
    levels,
    beatsS: beats.beats_s,
    barsS: beats.downbeats_s,
    positions: beats.beat_positions,
    beatsPerBar: bpb,
    meters: metersFromSections(beats.beats_s, bpb, beats.sections ?? []),
    bars: barNumbers(beats.beat_positions),
    steady: beats.steady ?? true,
    tempoBpm: beats.tempo_bpm,
    onsetsS: onsets.onsets_s,
    sectionsS: sections.sections_s,
    bands: [],
    bandRateHz: 1,
  };
  try {
    const feats = ok(await api.audio.GET("/v1/audio/{audio_id}/features", { params: { path, query: { format: "f32" } } }));
    ref.bandRateHz = feats.frame_rate_hz;
    for (const name of LANES) {
      const packed = feats.packed?.[name];
      if (!packed) continue;
      const raw = decodeBase64(packed.data as unknown as string);
      const values = new Float32Array(raw.buffer, raw.byteOffset, raw.byteLength / 4);
      ref.bands.push({ name: name.replace("band_", ""), values });
    }
  } catch {
    // The lanes are optional: the timeline works without them.
  }
  return ref;
}
