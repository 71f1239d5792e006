"""How often a beam returned the mover a planner later hit: per traced collision, the steps
on which some beam's reading lies on the collider's surface (within 6 cm, above the range
noise), how many beams gave them, the longest run of consecutive such steps, and how many
fell in the last 3 s. Reads `list.txt` in the given directory: one line per traced
episode, `TRACE_FILE WARNING_STEPS STEPS` (episodes.csv's collider_warning_steps and
steps). Standard library only.

usage: python3 scripts/lib/mover_returns.py DIR
"""
import json
import math
import statistics as st
import sys


def analyse(path, warn, steps):
    recs = [json.loads(line) for line in open(path)]
    hdr = recs[0]
    rows = [r for r in recs if r["type"] == "step"]
    out = next(r for r in recs if r["type"] == "outcome")
    if out["steps"] != int(steps):
        sys.exit(f"{path}: the trace has {out['steps']} steps, episodes.csv {steps}: not the same episode")
    beams = hdr["sensors"]["beams"]
    last = rows[-1]
    # The collider: the mover whose surface is nearest the vehicle at the last step.
    j = min(range(len(last["dynamic"])),
            key=lambda i: math.hypot(last["dynamic"][i]["x"] - last["x"], last["dynamic"][i]["y"] - last["y"])
            - last["dynamic"][i]["radius"])
    hits = []
    for s in rows:
        d = s["dynamic"][j]
        c, sn = math.cos(s["yaw"]), math.sin(s["yaw"])
        for b, r in enumerate(s["ranges"]):
            if r is None:
                continue
            bm = beams[b]
            a = s["yaw"] + bm["angle"]
            mx = s["x"] + c * bm["mount_x"] - sn * bm["mount_y"]
            my = s["y"] + sn * bm["mount_x"] + c * bm["mount_y"]
            px, py = mx + r * math.cos(a), my + r * math.sin(a)
            if abs(math.hypot(px - d["x"], py - d["y"]) - d["radius"]) < 0.06:
                hits.append((s["step"], b))
    at = sorted({h[0] for h in hits})
    run = best = 0
    prev = None
    for k in at:
        run = run + 1 if prev is not None and k == prev + 1 else 1
        best = max(best, run)
        prev = k
    return dict(steps=len(at), beams=len({h[1] for h in hits}), run=best,
                last3=sum(1 for k in at if k >= len(rows) - 30),
                seen1=warn != "never" and int(warn) >= 10)


def main():
    d = sys.argv[1]
    res = [analyse(f"{d}/{f}", w, n) for f, w, n in (line.split() for line in open(f"{d}/list.txt"))]
    seen = [r for r in res if r["seen1"]]
    print(f"collisions with movers: {len(res)}, of which a beam returned the mover >= 1 s before contact: {len(seen)}")
    if not seen:
        return
    for key, what in (("steps", "steps with a return from it"), ("beams", "beams that returned it"),
                      ("run", "longest run of consecutive steps"), ("last3", "steps with a return in the last 3 s")):
        v = [r[key] for r in seen]
        q = st.quantiles(v, n=4) if len(v) > 1 else [v[0]] * 3
        print(f"  {what}: median {st.median(v)}, quartiles {q[0]}-{q[2]}, range {min(v)}-{max(v)}")
    print(f"  returned on >= 5 steps: {sum(r['steps'] >= 5 for r in seen)}; by >= 2 beams: "
          f"{sum(r['beams'] >= 2 for r in seen)}; with a run of >= 3 consecutive steps: {sum(r['run'] >= 3 for r in seen)}")


if __name__ == "__main__":
    main()
