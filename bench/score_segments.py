"""Agreement of two segmentations of the same points (bench/compare_region_growing.sh).

Usage: score_segments.py OURS PEER [TOP]
Each file holds one segment per line, its point indices separated by spaces. Prints one line:
  "COUNT_OURS COUNT_PEER SAME TOP_SIZES_OURS TOP_SIZES_PEER TOP_JACCARD WEIGHTED_JACCARD"
SAME: identical sets of segments (yes/no). TOP_SIZES: the TOP largest segment sizes, '/'-joined.
TOP_JACCARD: for each of our TOP largest segments, |A & B| / |A | B| with the peer's segment
sharing the most points with it. WEIGHTED_JACCARD: that best Jaccard averaged over all of our
segments weighted by their size (1.000 = every segment matched exactly)."""
import sys


def read(path):
    with open(path) as f:
        return [frozenset(map(int, line.split())) for line in f if line.strip()]


def main():
    ours, peer = read(sys.argv[1]), read(sys.argv[2])
    top = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    owner = {}
    for k, s in enumerate(peer):
        for i in s:
            owner[i] = k

    def best_jaccard(a):
        votes = {}
        for i in a:
            k = owner.get(i)
            if k is not None:
                votes[k] = votes.get(k, 0) + 1
        if not votes:
            return 0.0
        k, shared = max(votes.items(), key=lambda kv: (kv[1], -kv[0]))
        return shared / len(a | peer[k])

    ours.sort(key=len, reverse=True)
    peer_sizes = sorted((len(s) for s in peer), reverse=True)
    jac = [best_jaccard(a) for a in ours]
    total = sum(len(a) for a in ours)
    weighted = sum(j * len(a) for j, a in zip(jac, ours)) / total if total else 0.0
    same = "yes" if sorted(map(sorted, ours)) == sorted(map(sorted, peer)) else "no"
    sizes = lambda v: "/".join(str(x) for x in v[:top]) or "-"
    print(len(ours), len(peer), same, sizes([len(a) for a in ours]), sizes(peer_sizes),
          "/".join(f"{j:.3f}" for j in jac[:top]) or "-", f"{weighted:.3f}")


if __name__ == "__main__":
    main()
