#!/usr/bin/env bash
echo "ios-app/scripts/test-linux.sh: not written yet"; exit 2
