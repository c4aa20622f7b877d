#!/usr/bin/env python3
"""Hooke's benchmark cloth in NVIDIA Warp, on the CPU, for scripts/warp-compare.sh.

The model is the one `hooke bench --scene cloth --integrator euler` steps with
its defaults (rust/hooke/src/scene/cloth.rs, force/mod.rs, integrator/euler.rs):

- a W x H grid, node (i, j) = index j*W + i at (i h, 0, j h), h = 1/(W-1) m;
- node mass 0.1 h^2 kg (0.1 kg/m^2), nodes (0, 0) and (W-1, 0) pinned;
- structural springs (i,j)-(i+1,j), (i,j)-(i,j+1): k 50 N/m, rest h;
  shear (i,j)-(i+1,j+1), (i+1,j)-(i,j+1): k 50 N/m, rest h sqrt 2;
  bending (i,j)-(i+2,j), (i,j)-(i,j+2): k 10 N/m, rest 2h;
  a 0.002 N*s/m dashpot along every spring;
- force on end a, with d = x_b - x_a, l = |d|: (k (l - L) + c (v_b - v_a).d / l) d / l,
  the negation on end b;
- gravity (0, -9.81, 0) m/s^2, no drag, no floor;
- semi-implicit Euler, v += dt a, x += dt v, with a = 0 on pinned nodes;
- dt = 0.1 sqrt(m / (4 (50 + 50 + 10))), all in float32.

It runs --check-steps steps from rest, prints sum_y (sum of the y coordinates,
added up in float64 as Hooke does), optionally compares every position with a
`hooke bench --dump` file, then times --steps more steps, one at a time, and
prints one JSON object.
"""

import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
import warp as wp

STRUCTURAL_K, SHEAR_K, BENDING_K = 50.0, 50.0, 10.0
DAMPING = 0.002
AREAL_DENSITY = 0.1
GRAVITY = (0.0, -9.81, 0.0)


@wp.kernel
def spring_forces(
    x: wp.array(dtype=wp.vec3),
    v: wp.array(dtype=wp.vec3),
    ends_a: wp.array(dtype=wp.int32),
    ends_b: wp.array(dtype=wp.int32),
    rest: wp.array(dtype=wp.float32),
    k: wp.array(dtype=wp.float32),
    c: wp.array(dtype=wp.float32),
    f: wp.array(dtype=wp.vec3),
):
    s = wp.tid()
    a = ends_a[s]
    b = ends_b[s]
    d = x[b] - x[a]
    dv = v[b] - v[a]
    l = wp.sqrt(wp.dot(d, d))
    # Same guard as Hooke: a zero-length spring gives no force rather than NaN.
    inv = float(0.0)
    if l > 0.0:
        inv = 1.0 / l
    coef = (k[s] * (l - rest[s]) + c[s] * wp.dot(d, dv) * inv) * inv
    fa = coef * d
    wp.atomic_add(f, a, fa)
    wp.atomic_sub(f, b, fa)


@wp.kernel
def integrate(
    x: wp.array(dtype=wp.vec3),
    v: wp.array(dtype=wp.vec3),
    f: wp.array(dtype=wp.vec3),
    inv_mass: wp.array(dtype=wp.float32),
    gravity: wp.vec3,
    dt: wp.float32,
):
    n = wp.tid()
    w = inv_mass[n]
    acc = wp.vec3(0.0, 0.0, 0.0)
    # Pinned nodes (inverse mass 0) do not accelerate, gravity included.
    if w > 0.0:
        acc = w * f[n] + gravity
    vn = v[n] + dt * acc
    v[n] = vn
    x[n] = x[n] + dt * vn
    # Clearing here saves a separate zeroing pass before the next step's forces.
    f[n] = wp.vec3(0.0, 0.0, 0.0)


def cloth(w, h):
    """Positions, inverse masses, springs (a, b, rest, k, c) and dt, as Hooke builds them."""
    sp = 1.0 / (w - 1)
    m = AREAL_DENSITY * sp * sp
    jj, ii = np.meshgrid(np.arange(h), np.arange(w), indexing="ij")
    pos = np.stack([ii * sp, np.zeros_like(ii, dtype=np.float64), jj * sp], axis=-1).reshape(-1, 3)
    inv = np.full(w * h, 1.0 / m)
    inv[0] = inv[w - 1] = 0.0
    idx = np.arange(w * h).reshape(h, w)  # idx[j, i] = j*w + i
    families = [
        (idx[:, :-1], idx[:, 1:], sp, STRUCTURAL_K),
        (idx[:-1, :], idx[1:, :], sp, STRUCTURAL_K),
        (idx[:-1, :-1], idx[1:, 1:], sp * math.sqrt(2.0), SHEAR_K),
        (idx[:-1, 1:], idx[1:, :-1], sp * math.sqrt(2.0), SHEAR_K),
        (idx[:, :-2], idx[:, 2:], 2.0 * sp, BENDING_K),
        (idx[:-2, :], idx[2:, :], 2.0 * sp, BENDING_K),
    ]
    a = np.concatenate([fa.ravel() for fa, _, _, _ in families]).astype(np.int32)
    b = np.concatenate([fb.ravel() for _, fb, _, _ in families]).astype(np.int32)
    rest = np.concatenate([np.full(fa.size, r) for fa, _, r, _ in families])
    k = np.concatenate([np.full(fa.size, kk) for fa, _, _, kk in families])
    c = np.full(a.size, DAMPING)
    dt = 0.1 * math.sqrt(m / (4.0 * (STRUCTURAL_K + SHEAR_K + BENDING_K)))
    return pos, inv, (a, b, rest, k, c), dt


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", default="100x100", help="WxH, as hooke bench --size")
    p.add_argument("--check-steps", type=int, default=100, help="steps before sum_y is taken (also the warm-up)")
    p.add_argument("--steps", type=int, default=100, help="timed steps after the check steps")
    p.add_argument("--compare", metavar="NPY", help="a `hooke bench --dump` file to compare every position with")
    args = p.parse_args()

    w, h = (int(t) for t in args.size.lower().split("x"))
    if w < 2 or h < 2:
        sys.exit("warp_cloth.py: cloth width and height must be at least 2")
    # Keeps the greeting off stdout, which carries only the JSON line.
    wp.config.log_level = wp.LOG_WARNING
    wp.init()
    dev = "cpu"
    pos, inv, (a, b, rest, k, c), dt = cloth(w, h)
    x = wp.array(pos.astype(np.float32), dtype=wp.vec3, device=dev)
    v = wp.zeros(w * h, dtype=wp.vec3, device=dev)
    f = wp.zeros(w * h, dtype=wp.vec3, device=dev)
    inv_mass = wp.array(inv.astype(np.float32), dtype=wp.float32, device=dev)
    springs = [
        wp.array(a, dtype=wp.int32, device=dev),
        wp.array(b, dtype=wp.int32, device=dev),
        wp.array(rest.astype(np.float32), dtype=wp.float32, device=dev),
        wp.array(k.astype(np.float32), dtype=wp.float32, device=dev),
        wp.array(c.astype(np.float32), dtype=wp.float32, device=dev),
    ]
    g = wp.vec3(*GRAVITY)
    dt32 = wp.float32(dt)
    # Recorded launches replay without re-packing the arguments each step,
    # the cheapest way Warp offers to launch the same kernel again.
    force_cmd = wp.launch(spring_forces, dim=a.size, inputs=[x, v, *springs, f], device=dev, record_cmd=True)
    integ_cmd = wp.launch(integrate, dim=w * h, inputs=[x, v, f, inv_mass, g, dt32], device=dev, record_cmd=True)

    def step():
        force_cmd.launch()
        integ_cmd.launch()

    t0 = time.perf_counter()
    for _ in range(args.check_steps):
        step()
    wp.synchronize()
    check_s = time.perf_counter() - t0
    xs = x.numpy()
    out = {
        "size": f"{w}x{h}",
        "nodes": w * h,
        "springs": int(a.size),
        "dt": dt,
        "check_steps": args.check_steps,
        "sum_y": float(xs[:, 1].astype(np.float64).sum()),
        "finite": bool(np.isfinite(xs).all()),
        "check_s": check_s,
    }
    if args.compare:
        ref = np.load(args.compare)
        if ref.shape != xs.shape:
            sys.exit(f"warp_cloth.py: {args.compare} has shape {ref.shape}, expected {xs.shape}")
        diff = np.abs(xs.astype(np.float64) - ref.astype(np.float64))
        out["max_abs_pos_diff"] = float(diff.max())
        # How far the nodes moved, to put the difference in scale.
        out["max_displacement"] = float(np.abs(ref.astype(np.float64) - pos).max())

    times = []
    for _ in range(args.steps):
        t = time.perf_counter()
        step()
        wp.synchronize()
        times.append(time.perf_counter() - t)
    if times:
        out["ms_per_step"] = 1e3 * statistics.median(times)
        out["ms_min"] = 1e3 * min(times)
        out["steps"] = len(times)
        # What a step costs beyond the kernels: the same two launches over one element
        # (after the timing, so the state they disturb is no longer used).
        tiny = [
            wp.launch(spring_forces, dim=1, inputs=[x, v, *springs, f], device=dev, record_cmd=True),
            wp.launch(integrate, dim=1, inputs=[x, v, f, inv_mass, g, wp.float32(0.0)], device=dev, record_cmd=True),
        ]
        over = []
        for _ in range(200):
            t = time.perf_counter()
            for cmd in tiny:
                cmd.launch()
            wp.synchronize()
            over.append(time.perf_counter() - t)
        out["launch_ms"] = 1e3 * statistics.median(over)
    out["warp"] = wp.__version__
    out["device"] = "cpu (Warp runs CPU kernels on one thread)"
    print(json.dumps(out))


if __name__ == "__main__":
    main()
