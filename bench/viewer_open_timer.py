#!/usr/bin/env python3
"""Times `cloudforge view FILE` from launch to the first LOD node served.

Prints one JSON line: seconds to the URL line, to lod.json and to the root node's bytes, whether
the tree came from the on-disk cache, the CPU seconds the view process used, and the root node's size. Used by viewer_large_cloud.sh.
"""
import json
import resource
import signal
import subprocess
import sys
import time
import urllib.request


def fetch(url):
    with urllib.request.urlopen(url, timeout=600) as response:
        return response.read()


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: viewer_open_timer.py CLOUDFORGE FILE [view options...]")
    cloudforge, cloud, extra = sys.argv[1], sys.argv[2], sys.argv[3:]
    start = time.monotonic()
    proc = subprocess.Popen([cloudforge, "view", cloud, "--port", "0", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        if " at " not in line:
            sys.exit("cloudforge view did not start: " + line + proc.stderr.read())
        url = line.split(" at ", 1)[1].split()[0].rstrip("/")
        at_url = time.monotonic() - start
        hierarchy = json.loads(fetch(url + "/api/layers/0/lod.json"))
        at_hierarchy = time.monotonic() - start
        root = fetch(url + "/api/layers/0/lod/0.bin")
        at_root = time.monotonic() - start
        info = json.loads(fetch(url + "/api/layers/0/info"))
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
    # CPU seconds of the view process (a fair figure on a busy machine, where wall time waits).
    used = resource.getrusage(resource.RUSAGE_CHILDREN)
    lod = info.get("lod") or {}
    print(json.dumps({
        "url_s": round(at_url, 3),
        "lod_json_s": round(at_hierarchy, 3),
        "first_node_s": round(at_root, 3),
        "cpu_s": round(used.ru_utime + used.ru_stime, 3),
        "from_cache": lod.get("from_cache"),
        "nodes": len(hierarchy.get("nodes", [])),
        "root_node_bytes": len(root),
        "lod_json_bytes": len(json.dumps(hierarchy)),
    }))


if __name__ == "__main__":
    main()
