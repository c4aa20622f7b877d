#!/usr/bin/env bash
# The app's logic that is not UI (android-app/core) on the JVM on Linux: compile its main and
# test sources together with the generated Kotlin bindings using kotlinc (no Gradle, no Android
# SDK), then run its JUnit 4 tests against the real release library through JNA.
#
# Usage: android-app/scripts/test-jvm.sh [LIB_DIR] [BINDINGS_DIR]
#        (defaults: target/release, target/bindings/kotlin; `make test-android-core` passes both)
# Env:   HOOKE_CACHE (default $HOME/.cache/hooke), KOTLIN_VERSION (default 2.4.20): the same
#        cached kotlinc as tests/kotlin/run.sh (scripts/kotlin-env.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
LIB_DIR=$(realpath "${1:-target/release}")
BINDINGS=${2:-target/bindings/kotlin}
CORE=android-app/core/src
PAPER_JSON=rust/hooke-cli/src/hong2016-tables.json
OUT=target/android-core-tests
SECONDS=0
say() { echo "test-android-core: $*"; }

[[ -f $LIB_DIR/libhooke_ffi.so ]] || { say "$LIB_DIR/libhooke_ffi.so missing (make bindings builds it)"; exit 1; }
[[ -n $(find "$BINDINGS" -name '*.kt' 2>/dev/null) ]] || { say "no bindings in $BINDINGS (make bindings)"; exit 1; }
[[ -f $PAPER_JSON ]] || { say "$PAPER_JSON missing"; exit 1; }

# kotlinc, JNA and JUnit (KOTLIN_HOME, KLIB, CP), shared with tests/kotlin/run.sh.
source scripts/kotlin-env.sh
rm -rf "$OUT" && mkdir -p "$OUT/resources"
# The paper's tables: the one JSON file `hooke paper` embeds, a classpath resource here as in Gradle.
cp "$PAPER_JSON" "$OUT/resources/"
DIRS=("$CORE/main/kotlin" "$CORE/test/kotlin" "$CORE/renderer/kotlin" "$CORE/rendererTest/kotlin")
mapfile -t SOURCES < <(find "$BINDINGS" "${DIRS[@]}" -name '*.kt' | sort)
mapfile -t TESTS < <(find "${DIRS[@]}" -name '*Test.kt' -exec grep -ohE '^class [A-Za-z]+Test\b' {} + |
    awk '{print "dev.hooke.core." $2}' | sort)
say "compiling ${#SOURCES[@]} Kotlin files (bindings, :core main and test) with kotlinc $KOTLIN_VERSION"
"$KOTLIN_HOME/bin/kotlinc-jvm" -nowarn -cp "$CP" -d "$OUT/android-core-tests.jar" "${SOURCES[@]}"
compiled=$SECONDS

# No panic backtraces in the expected-error tests; Mesa: no display probing (as the Makefile sets).
export RUST_BACKTRACE=0 NODEVICE_SELECT=1
say "running ${#TESTS[@]} JUnit classes against $LIB_DIR/libhooke_ffi.so"
java -Djna.library.path="$LIB_DIR" -cp "$OUT/android-core-tests.jar:$OUT/resources:$KLIB/kotlin-stdlib.jar:$CP" \
    dev.hooke.core.RunTestsKt "${TESTS[@]}"
say "ok (compile ${compiled}s, JUnit $((SECONDS - compiled))s)"
