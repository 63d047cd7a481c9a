"""Open3D 0.16 side of bench/check_gltf.sh: reads a GLB with o3d.io.read_triangle_mesh and
prints the median read time of N runs: "SECONDS VERTICES TRIANGLES OK|MISMATCH (file: V T)".
OK: the triangles match the index accessor, and the vertices the POSITION accessor or fewer
(Open3D's Assimp import joins vertices of identical position: stanford-bunny's duplicates, our
UV seam splits; EXPECTED, our own count after reading, is printed beside it)."""
import json
import struct
import sys
import time

import open3d as o3d

path, runs, expected = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
with open(path, "rb") as f:
    data = f.read()
magic, _, _ = struct.unpack_from("<4sII", data, 0)
assert magic == b"glTF", "not a GLB file"
(json_length,) = struct.unpack_from("<I", data, 12)
doc = json.loads(data[20:20 + json_length])
vertices = triangles = 0
for mesh in doc.get("meshes", []):
    for prim in mesh["primitives"]:
        vertices += doc["accessors"][prim["attributes"]["POSITION"]]["count"]
        if "indices" in prim:
            triangles += doc["accessors"][prim["indices"]]["count"] // 3
times = []
for _ in range(runs):
    start = time.perf_counter()
    mesh = o3d.io.read_triangle_mesh(path)
    times.append(time.perf_counter() - start)
times.sort()
ok = len(mesh.vertices) <= vertices and len(mesh.triangles) == triangles
print(f"{times[len(times) // 2]:.6f} {len(mesh.vertices)} {len(mesh.triangles)} "
      f"{'OK' if ok else 'MISMATCH'} (file: {vertices} {triangles}, ours: {expected})")
