import { describe, expect, it } from "vitest";
import { Transport } from "../src/app/transport";

describe("transport", () => {
  it("Space plays, and stopping returns to where playback started", () => {
    let now = 0;
    const t = new Transport(60, () => now);
    t.seek(10);
    t.toggle();
    now = 2500;
    expect(t.tick()).toBeCloseTo(12.5);
    t.toggle();
    expect(t.playing).toBe(false);
    expect(t.playheadS).toBe(10);
  });

  it("loops the selection and stops at the end", () => {
    let now = 0;
    const t = new Transport(30, () => now);
    t.loop = { startS: 5, endS: 8 };
    t.play();
    expect(t.playheadS).toBe(5);
    now = 3500;
    expect(t.tick()).toBe(5);
    t.loop = null;
    t.seek(29);
    now += 2000;
    expect(t.tick()).toBe(30);
    expect(t.playing).toBe(false);
  });
});
