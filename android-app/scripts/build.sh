#!/usr/bin/env bash
echo "android-app/scripts/build.sh: not written yet"; exit 2
