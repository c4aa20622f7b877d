#!/usr/bin/env bash
echo "android-app/scripts/test-jvm.sh: not written yet"; exit 2
