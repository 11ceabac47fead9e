// The preview pane's frame requests: one in flight, changes coalesced, the
// time of a playing scene advancing with the clock.

import * as assert from "assert";
import { FrameLoop } from "../../src/frameLoop";

function harness() {
  let clock = 0;
  const asked: number[] = [];
  const shown: number[] = [];
  const pending: (() => void)[] = [];
  const loop = new FrameLoop<number>({
    request: (t) => {
      asked.push(t);
      return new Promise((resolve) => pending.push(() => resolve(t)));
    },
    show: (f) => shown.push(f),
    now: () => clock,
  });
  const answer = async () => {
    pending.shift()?.();
    // Let the promise callbacks run.
    for (let i = 0; i < 5; i++) await Promise.resolve();
  };
  return { loop, asked, shown, answer, tick: (ms: number) => (clock += ms) };
}

describe("frame loop", () => {
  it("keeps one request in flight and asks once more for the changes meanwhile", async () => {
    const h = harness();
    h.loop.play(false);
    assert.deepStrictEqual(h.asked, [0]);
    h.loop.changed();
    h.loop.changed();
    h.loop.changed();
    assert.strictEqual(h.asked.length, 1, "nothing more while one is in flight");
    await h.answer();
    assert.strictEqual(h.asked.length, 2, "one more for the three changes");
    await h.answer();
    assert.strictEqual(h.asked.length, 2, "paused and nothing changed: quiet");
    assert.deepStrictEqual(h.shown, [0, 0]);
  });

  it("plays: each answer is followed by the frame at the time passed", async () => {
    const h = harness();
    h.loop.changed();
    h.tick(500);
    await h.answer();
    h.tick(250);
    await h.answer();
    assert.deepStrictEqual(h.asked, [0, 0.5, 0.75]);
    h.loop.play(false);
    h.tick(1000);
    assert.strictEqual(h.loop.time(), 0.75, "paused: the time stands");
  });

  it("seeks", async () => {
    const h = harness();
    h.loop.play(false);
    await h.answer();
    h.loop.seek(3);
    assert.deepStrictEqual(h.asked, [0, 3]);
    h.loop.dispose();
    await h.answer();
    h.loop.changed();
    assert.strictEqual(h.asked.length, 2, "a closed pane asks nothing");
  });
});
