"""Scores registration runs against a trial set (bench/compare_registration.sh; numpy).

  score_registration.py DIR NAME=OUTPUT... [--ours NAME] [--detail]

DIR/trials.txt: `id source.pcd target.pcd group init[16] truth[16]`; each OUTPUT: `id seconds m[16]`
(4x4 row-major, source -> target). Per trial: the rotation error is the angle of
R_est R_true^T in degrees; the translation error is how far apart the estimate and the truth put
the centre of the source's bounding box, in % of that box's diagonal (independent of where the
origin lies). Success: rotation < 1 degree and translation < 1%. A trial missing from an output
counts as a failure with no time. Prints, per group, each run's success count / total and median
time (over all its trials of the group), then the ratio of median times NAME / ours where a run
named `cloudforge` (or --ours) is given; --detail adds each run's median errors."""
import sys

import numpy as np

MAX_ROT_DEG = 1.0
MAX_TRANS_PCT = 1.0


def read_pcd_xyz(path):
    """x y z of an ascii or binary PCD (binary_compressed is refused)."""
    with open(path, "rb") as f:
        head = {}
        while True:
            line = f.readline()
            if not line:
                raise ValueError(path + ": no DATA line")
            w = line.decode("ascii", "replace").split()
            if not w or w[0].startswith("#"):
                continue
            head[w[0].upper()] = w[1:]
            if w[0].upper() == "DATA":
                break
        fields, sizes, types = head["FIELDS"], [int(s) for s in head["SIZE"]], head["TYPE"]
        counts = [int(c) for c in head.get("COUNT", ["1"] * len(fields))]
        n = int(head["POINTS"][0])
        kind = head["DATA"][0].lower()
        if kind == "ascii":
            cols = np.cumsum([0] + counts)
            rows = np.loadtxt(f, ndmin=2, max_rows=n)
            pts = np.stack([rows[:, cols[fields.index(a)]] for a in "xyz"], axis=1)
        elif kind == "binary":
            # PCD types F/I/U with SIZE bytes map to numpy's f/i/u; padding fields ("_") get unique names
            dtype = np.dtype([("%s_%d" % (fl, i), "<%s%d" % (t.lower(), s), (c,))
                              for i, (fl, s, t, c) in enumerate(zip(fields, sizes, types, counts))])
            rec = np.frombuffer(f.read(dtype.itemsize * n), dtype=dtype, count=n)
            pts = np.stack([rec["%s_%d" % (a, fields.index(a))][:, 0] for a in "xyz"], axis=1).astype(float)
        else:
            raise ValueError(path + ": DATA " + kind + " not supported")
    return pts[np.isfinite(pts).all(axis=1)]


def read_trials(folder):
    trials = []
    with open(folder + "/trials.txt") as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            pts = read_pcd_xyz(folder + "/" + w[1])
            lo, hi = pts.min(0), pts.max(0)
            truth = np.array(w[20:36], dtype=float).reshape(4, 4)
            trials.append({"id": w[0], "group": w[3], "truth": truth,
                           "centre": (lo + hi) / 2, "diag": np.linalg.norm(hi - lo)})
    return trials


def read_output(path):
    out = {}
    with open(path) as f:
        for line in f:
            w = line.split()
            if len(w) == 18:
                out[w[0]] = (float(w[1]), np.array(w[2:], dtype=float).reshape(4, 4))
    return out


def errors(trial, m):
    r = m[:3, :3] @ trial["truth"][:3, :3].T
    rot = np.degrees(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1)))
    c = np.append(trial["centre"], 1)
    trans = 100 * np.linalg.norm((m @ c - trial["truth"] @ c)[:3]) / trial["diag"]
    return rot, trans


def score(trials, output):
    """Per group: (successes, total, median seconds, median rotation error, median translation %)."""
    groups = {}
    for t in trials:
        g = groups.setdefault(t["group"], {"ok": 0, "n": 0, "s": [], "rot": [], "trans": []})
        g["n"] += 1
        if t["id"] not in output:
            g["rot"].append(np.inf)
            g["trans"].append(np.inf)
            continue
        seconds, m = output[t["id"]]
        rot, trans = errors(t, m)
        g["ok"] += int(rot < MAX_ROT_DEG and trans < MAX_TRANS_PCT)
        g["s"].append(seconds)
        g["rot"].append(rot)
        g["trans"].append(trans)
    med = lambda a: float(np.median(a)) if a else float("nan")
    return {k: (g["ok"], g["n"], med(g["s"]), med(g["rot"]), med(g["trans"])) for k, g in groups.items()}


def group_order(name):
    digits = "".join(ch for ch in name if ch.isdigit())
    return (name.rstrip("0123456789"), int(digits) if digits else -1, name)


def table(title, names, groups, cell, width):
    print(title)
    print("%-8s" % "group" + "".join(" %*s" % (width, n) for n in names))
    for g in groups:
        print("%-8s" % g + "".join(" %*s" % (width, cell(n, g)) for n in names))
    print()


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    ours = sys.argv[sys.argv.index("--ours") + 1] if "--ours" in sys.argv else "cloudforge"
    if "--ours" in sys.argv:
        args.remove(ours)
    folder, runs = args[0], [a.split("=", 1) for a in args[1:]]
    trials = read_trials(folder)
    scores = {name: score(trials, read_output(path)) for name, path in runs}
    names = [name for name, _ in runs]
    groups = sorted({t["group"] for t in trials}, key=group_order)
    width = max(14, max(len(n) for n in names))
    table("success (rot < %g deg, trans < %g%% of bbox diagonal) / trials, median seconds"
          % (MAX_ROT_DEG, MAX_TRANS_PCT), names, groups,
          lambda n, g: "%d/%d %.3fs" % (scores[n][g][0], scores[n][g][1], scores[n][g][2]), width)
    if "--detail" in sys.argv:
        table("median rotation error (deg) / translation error (% of diagonal)", names, groups,
              lambda n, g: "%.2f/%.2f" % (scores[n][g][3], scores[n][g][4]), width)
    if ours in scores:
        others = [n for n in names if n != ours]
        table("median time ratio NAME / %s" % ours, others, groups,
              lambda n, g: "%.2fx" % (scores[n][g][2] / scores[ours][g][2]), width)


if __name__ == "__main__":
    main()
