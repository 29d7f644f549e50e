import { describe, expect, it } from "vitest";
import { History } from "../src/timeline/history";

describe("undo stack", () => {
  it("undoes and redoes every step in order", () => {
    const h = new History<number>(0);
    h.push(1, "a");
    h.push(2, "b");
    h.push(3, "c");
    expect(h.undo()).toBe(2);
    expect(h.undo()).toBe(1);
    expect(h.redo()).toBe(2);
    expect(h.state).toBe(2);
    expect(h.undo()).toBe(1);
    expect(h.undo()).toBe(0);
    expect(h.undo()).toBeNull();
    expect(h.state).toBe(0);
  });

  it("a new edit after undo drops the redo branch", () => {
    const h = new History<string>("x");
    h.push("y", "1");
    h.undo();
    h.push("z", "2");
    expect(h.canRedo).toBe(false);
    expect(h.undo()).toBe("x");
  });

  it("a drag is one step however many states it pushed", () => {
    const h = new History<number>(0);
    h.push(5, "other");
    for (let i = 1; i <= 30; i++) h.push(100 + i, "move", "drag-1");
    h.seal();
    for (let i = 1; i <= 5; i++) h.push(200 + i, "move", "drag-1");
    expect(h.state).toBe(205);
    expect(h.undo()).toBe(130);
    expect(h.undo()).toBe(5);
    expect(h.undo()).toBe(0);
  });

  it("keeps at most its limit", () => {
    const h = new History<number>(0, 10);
    for (let i = 1; i <= 50; i++) h.push(i, "n");
    let n = 0;
    while (h.undo() !== null) n++;
    expect(n).toBe(10);
    expect(h.state).toBe(40);
  });
});
