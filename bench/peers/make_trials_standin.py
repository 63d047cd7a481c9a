"""Stand-in trial set for bench/compare_registration.sh until `bench_registration make` exists
(numpy only; run with /usr/bin/python3).

  make_trials_standin.py DIR MESH.obj [TRIALS] [SEED]

Each trial: two independent area-uniform samples of the mesh (POINTS each, face normals), each cut
by a half-space through the centroid that keeps the KEEP fraction of the points, the two cut
directions 60-120 degrees apart (a partial, overlapping pair, as two scans from viewpoints that
far apart would give); Gaussian noise of NOISE x the mesh's bbox diagonal on every coordinate.
The target stays in the mesh frame; the source is moved by a uniformly random rotation and a
translation of up to half the diagonal, so truth (source -> target) is arbitrary. The initial
guess is truth followed by a rotation of the group's angle (10/20/30/45/60/90 degrees) about a
random axis through the moved source's centroid. Writes DIR/trials.txt (the contract in
bench/compare_registration.sh) and binary PCDs with x y z normal_x normal_y normal_z."""
import sys

import numpy as np

ANGLES = (10, 20, 30, 45, 60, 90)
POINTS = 10000  # samples per cloud before the cut
KEEP = 0.6  # fraction of the samples each half-space cut keeps
NOISE = 0.002  # Gaussian sigma per coordinate, as a fraction of the bbox diagonal


def read_obj(path):
    v, f = [], []
    with open(path) as obj:
        for line in obj:
            w = line.split()
            if w and w[0] == "v":
                v.append([float(x) for x in w[1:4]])
            elif w and w[0] == "f":
                idx = [int(x.split("/")[0]) for x in w[1:]]
                f.extend([idx[0], idx[i], idx[i + 1]] for i in range(1, len(idx) - 1))
    v, f = np.array(v), np.array(f) - 1
    return v, np.where(f < 0, f + len(v) + 1, f)  # negative OBJ indices count from the end


def sample(v, f, n, rng):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    cross = np.cross(b - a, c - a)
    area = np.linalg.norm(cross, axis=1)
    face = rng.choice(len(f), n, p=area / area.sum())
    r1, r2 = np.sqrt(rng.random(n)), rng.random(n)  # uniform barycentric coordinates
    pts = (1 - r1)[:, None] * a[face] + (r1 * (1 - r2))[:, None] * b[face] + (r1 * r2)[:, None] * c[face]
    return pts, cross[face] / np.maximum(area[face], 1e-300)[:, None]


def rotation(axis, degrees):
    x, y, z = axis / np.linalg.norm(axis)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    t = np.radians(degrees)
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k


def random_rotation(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rigid(r, t):
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, t
    return m


def unit_at_angle(d, degrees, rng):
    """A unit vector `degrees` away from unit vector d, in a random direction."""
    p = np.cross(d, rng.normal(size=3))
    return rotation(p, degrees) @ d


def cut(pts, nrm, centre, d):
    s = (pts - centre) @ d
    keep = s >= np.quantile(s, 1 - KEEP)
    return pts[keep], nrm[keep], s[keep].min()


def write_pcd(path, pts, nrm):
    data = np.hstack([pts, nrm]).astype("<f4")
    header = ("VERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\nSIZE 4 4 4 4 4 4\n"
              "TYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
              "POINTS %d\nDATA binary\n" % (len(data), len(data)))
    with open(path, "wb") as out:
        out.write(header.encode())
        out.write(data.tobytes())


def main():
    folder, mesh = sys.argv[1], sys.argv[2]
    trials = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    rng = np.random.default_rng(int(sys.argv[4]) if len(sys.argv) > 4 else 1)
    v, f = read_obj(mesh)
    diag = np.linalg.norm(v.max(0) - v.min(0))
    centre = v.mean(0)
    lines, overlaps = [], []
    for angle in ANGLES:
        for k in range(trials):
            d1 = rng.normal(size=3)
            d1 /= np.linalg.norm(d1)
            d2 = unit_at_angle(d1, rng.uniform(60, 120), rng)
            src, src_n, _ = cut(*sample(v, f, POINTS, rng), centre, d1)
            tgt, tgt_n, tgt_cut = cut(*sample(v, f, POINTS, rng), centre, d2)
            overlaps.append(np.mean((src - centre) @ d2 >= tgt_cut))  # source share in both cuts
            src = src + rng.normal(scale=NOISE * diag, size=src.shape)
            tgt = tgt + rng.normal(scale=NOISE * diag, size=tgt.shape)
            move = rigid(random_rotation(rng), rng.uniform(-0.5, 0.5, 3) * diag / np.sqrt(3))
            src = src @ move[:3, :3].T + move[:3, 3]
            src_n = src_n @ move[:3, :3].T
            truth = np.linalg.inv(move)
            c = truth[:3, :3] @ src.mean(0) + truth[:3, 3]  # the source centroid in the target frame
            r = rotation(rng.normal(size=3), angle)
            init = rigid(r, c - r @ c) @ truth
            name = "rot%d_%02d" % (angle, k)
            write_pcd("%s/%s_src.pcd" % (folder, name), src, src_n)
            write_pcd("%s/%s_tgt.pcd" % (folder, name), tgt, tgt_n)
            lines.append(" ".join([name, name + "_src.pcd", name + "_tgt.pcd", "rot%d" % angle] +
                                  ["%.17g" % x for x in np.concatenate([init.ravel(), truth.ravel()])]))
    with open(folder + "/trials.txt", "w") as out:
        out.write("\n".join(lines) + "\n")
    print("stand-in: %d trials, ~%d points per cloud, source overlap with target %.0f-%.0f%% (mean %.0f%%)"
          % (len(lines), KEEP * POINTS, 100 * min(overlaps), 100 * max(overlaps), 100 * np.mean(overlaps)),
          file=sys.stderr)


if __name__ == "__main__":
    main()
