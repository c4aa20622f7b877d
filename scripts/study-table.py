#!/usr/bin/env python3
"""Markdown tables of the one-second studies (docs/study/*/accuracy.json).

Usage: scripts/study-table.py docs/study/*/accuracy.json

Per scene: today's default (euler at its auto step), the two methods the
study names ("accurate", "real time"), and projective TR-BDF2 and BDF2 at the frame
steps, with error, real-time factor and strain. The README's large-step
tables are this script's output.
"""
import json
import sys

FRAMES = (30, 60, 120)

# The projective schemes shown at the frame steps, the default first.
SCHEMES = ("tr-bdf2", "bdf2")


def label(m):
    if m["integrator"] != "projective":
        return m["integrator"]
    return f"projective {m['scheme']} {m['global_solve']} x{m['iterations']}"


def step(dt):
    inv = 1.0 / dt
    return f"1/{round(inv)} s" if abs(inv - round(inv)) < 1e-6 * inv else f"{dt:.2e} s"


def row(name, method, dt, rt, rms, com, strain, stable=True):
    verdict = "" if stable else " (unstable)"
    return (
        f"| {name} | {method} | {step(dt)} | {rt:.2f}x | {rms * 1e3:.1f} | {com * 1e3:.1f} | "
        f"{strain * 100:.0f}%{verdict} |"
    )


def scene_rows(d):
    out = []
    methods = d["methods"]
    for key, name in (("baseline", "today's default"), ("accurate", "accurate"), ("realtime", "real time")):
        m = methods.get(key)
        if m is None:
            out.append(f"| {name} | none | | | | | |")
            continue
        out.append(
            row(
                name,
                label(m),
                m["dt"],
                m["realtime_factor"],
                m["rms_error_m"],
                m["com_error_m"],
                m["max_strain"],
            )
        )
    solve = "multigrid" if d["scene"] == "cloth" else "direct"
    curves = [
        c
        for scheme in SCHEMES
        for c in d["integrators"]
        if c["integrator"] == "projective" and c["scheme"] == scheme and c["global_solve"] == solve
    ]
    for curve in curves:
        for p in curve["points_f32"]:
            frames = 1.0 / p["dt"]
            if p["skipped"] or min(abs(frames - f) for f in FRAMES) > 1e-6 * frames:
                continue
            if p["rms_error"] is None:
                out.append(f"| | {curve['label']} | {step(p['dt'])} | | unstable | | |")
                continue
            out.append(
                row(
                    "",
                    curve["label"],
                    p["dt"],
                    p["realtime_factor"],
                    p["rms_error"],
                    p["com_error"],
                    p["max_strain"],
                    p["stable"],
                )
            )
    return out


def main(paths):
    studies = [json.load(open(p)) for p in paths]
    studies.sort(key=lambda d: (d["scene"] != "cloth", d["nodes"]))
    for d in studies:
        ref = d["reference"]
        print(
            f"**{d['scene']} {d['size']}** ({d['nodes']} nodes; reference RK4 f64 at {ref['dt']:.2e} s, "
            f"{ref['rms_vs_double_step'] * 1e3:.2g} mm from the run at twice its step)\n"
        )
        print("| | method | dt | real time | RMS mm | COM mm | max strain |")
        print("|---|---|---:|---:|---:|---:|---:|")
        print("\n".join(scene_rows(d)))
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
