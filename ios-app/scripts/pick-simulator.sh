#!/usr/bin/env bash
# Prints the UDID of an available iPhone simulator on the newest iOS runtime installed, read
# from `xcrun simctl list devices available` (JSON), so CI never names a device that the
# runner image lacks. Env: HOOKE_SIM_FAMILY (default iPhone; e.g. iPad).
set -euo pipefail
xcrun simctl list devices available --json | python3 -c '
import json, os, re, sys
family = os.environ.get("HOOKE_SIM_FAMILY", "iPhone")
best = None
for runtime, devices in json.load(sys.stdin)["devices"].items():
    m = re.search(r"SimRuntime\.iOS-(\d+)-(\d+)", runtime)
    if not m:
        continue
    version = (int(m.group(1)), int(m.group(2)))
    for d in devices:
        if d.get("isAvailable", True) and d["name"].startswith(family):
            key = (version, d["name"])
            if best is None or key > best[0]:
                best = (key, d["udid"], d["name"])
if best is None:
    sys.exit(f"no available {family} simulator (xcrun simctl list devices available)")
print(f"{best[2]} iOS {best[0][0][0]}.{best[0][0][1]}: {best[1]}", file=sys.stderr)
print(best[1])
'
