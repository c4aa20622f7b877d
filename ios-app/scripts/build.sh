#!/usr/bin/env bash
echo "ios-app/scripts/build.sh: not written yet"; exit 2
