#!/usr/bin/env bash
# Kotlin bindings on the JVM: compile the generated bindings and tests/kotlin/*.kt with kotlinc
# (npm package kotlin-compiler, cached outside the repo), run the JUnit 4 tests against the
# release library through JNA, then print the FFI benchmark figures.
#
# Usage: tests/kotlin/run.sh [LIB_DIR] [BINDINGS_DIR]   (defaults: target/release, target/bindings/kotlin)
# Env: HOOKE_CACHE (default $HOME/.cache/hooke), KOTLIN_VERSION (default 2.4.20); HOOKE_SOAK_FRAMES=N
# also runs the soak (tests/kotlin/Soak.kt: N frames of two scenes, memory flat within 1 MB).
set -euo pipefail
cd "$(dirname "$0")/../.."
LIB_DIR=$(realpath "${1:-target/release}")
BINDINGS=${2:-target/bindings/kotlin}
OUT=target/kotlin-tests
SECONDS=0

[[ -f $LIB_DIR/libhooke_ffi.so ]] || { echo "test-kotlin: $LIB_DIR/libhooke_ffi.so missing (make bindings builds it)"; exit 1; }
[[ -n $(find "$BINDINGS" -name '*.kt' 2>/dev/null) ]] || { echo "test-kotlin: no bindings in $BINDINGS (make bindings)"; exit 1; }

say() { echo "test-kotlin: $*"; }
# kotlinc, JNA and JUnit (KOTLIN_HOME, KLIB, CP), shared with android-app/scripts/test-jvm.sh.
source scripts/kotlin-env.sh
mkdir -p "$OUT"
echo "test-kotlin: compiling $(find "$BINDINGS" -name '*.kt' | wc -l) binding file(s) and $(ls tests/kotlin/*.kt | wc -l) test file(s)"
"$KOTLIN_HOME/bin/kotlinc-jvm" -nowarn -cp "$CP" -d "$OUT/hooke-tests.jar" \
    $(find "$BINDINGS" -name '*.kt') tests/kotlin/*.kt
compiled=$SECONDS

RUN=(java -Djna.library.path="$LIB_DIR" -cp "$OUT/hooke-tests.jar:$KLIB/kotlin-stdlib.jar:$CP")
export RUST_BACKTRACE=0
"${RUN[@]}" org.junit.runner.JUnitCore dev.hooke.test.SimulationTest dev.hooke.test.AppCoreTest
tested=$SECONDS
"${RUN[@]}" dev.hooke.test.BenchKt
benched=$SECONDS
if [[ -n ${HOOKE_SOAK_FRAMES:-} ]]; then
    # A fixed heap, touched up front, and no JIT: then garbage and compiled code do not move RSS,
    # native memory would.
    java -Xint -Xms256m -Xmx256m -XX:+AlwaysPreTouch -XX:+UseSerialGC -Djna.library.path="$LIB_DIR" \
        -cp "$OUT/hooke-tests.jar:$KLIB/kotlin-stdlib.jar:$CP" dev.hooke.test.SoakKt
fi
echo "test-kotlin: ok (compile ${compiled}s, JUnit $((tested - compiled))s, bench $((benched - tested))s${HOOKE_SOAK_FRAMES:+, soak $((SECONDS - benched))s})"
