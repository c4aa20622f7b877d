#!/usr/bin/env bash
# Kotlin bindings on the JVM: compile the generated bindings and tests/kotlin/*.kt with kotlinc
# (npm package kotlin-compiler, cached outside the repo), run the JUnit 4 tests against the
# release library through JNA, then print the FFI benchmark figures.
#
# Usage: tests/kotlin/run.sh [LIB_DIR] [BINDINGS_DIR]   (defaults: target/release, target/bindings/kotlin)
# Env: HOOKE_CACHE (default $HOME/.cache/hooke), KOTLIN_VERSION (default 2.4.20).
set -euo pipefail
cd "$(dirname "$0")/../.."
LIB_DIR=$(realpath "${1:-target/release}")
BINDINGS=${2:-target/bindings/kotlin}
CACHE=${HOOKE_CACHE:-$HOME/.cache/hooke}
KOTLIN_VERSION=${KOTLIN_VERSION:-2.4.20}
KOTLIN_HOME=$CACHE/kotlin-compiler-$KOTLIN_VERSION
OUT=target/kotlin-tests
SECONDS=0

[[ -f $LIB_DIR/libhooke_ffi.so ]] || { echo "test-kotlin: $LIB_DIR/libhooke_ffi.so missing (make bindings builds it)"; exit 1; }
[[ -n $(find "$BINDINGS" -name '*.kt' 2>/dev/null) ]] || { echo "test-kotlin: no bindings in $BINDINGS (make bindings)"; exit 1; }

if [[ ! -x $KOTLIN_HOME/bin/kotlinc-jvm ]]; then
    echo "test-kotlin: fetching kotlin-compiler@$KOTLIN_VERSION from npm into $KOTLIN_HOME"
    mkdir -p "$CACHE"
    tmp=$(mktemp -d "$CACHE/kotlin.XXXXXX")
    (cd "$tmp" && npm pack --silent "kotlin-compiler@$KOTLIN_VERSION" >/dev/null && tar xzf kotlin-compiler-*.tgz)
    chmod +x "$tmp"/package/bin/*
    rm -rf "$KOTLIN_HOME" && mv "$tmp/package" "$KOTLIN_HOME" && rm -rf "$tmp"
fi
JARS=/usr/share/java
if [[ ! -f $JARS/jna.jar || ! -f $JARS/junit4.jar || ! -f $JARS/hamcrest.jar ]]; then
    echo "test-kotlin: installing JNA and JUnit 4 (apt-get install libjna-java junit4)"
    apt-get install -y -q libjna-java junit4 >/dev/null
fi
command -v java >/dev/null || { echo "test-kotlin: java not found (apt-get install default-jdk-headless)"; exit 1; }

KLIB=$KOTLIN_HOME/lib
CP=$JARS/jna.jar:$JARS/junit4.jar:$JARS/hamcrest.jar:$KLIB/kotlin-test.jar:$KLIB/kotlin-test-junit.jar
mkdir -p "$OUT"
echo "test-kotlin: compiling $(find "$BINDINGS" -name '*.kt' | wc -l) binding file(s) and $(ls tests/kotlin/*.kt | wc -l) test file(s)"
"$KOTLIN_HOME/bin/kotlinc-jvm" -nowarn -cp "$CP" -d "$OUT/hooke-tests.jar" \
    $(find "$BINDINGS" -name '*.kt') tests/kotlin/*.kt
compiled=$SECONDS

RUN=(java -Djna.library.path="$LIB_DIR" -cp "$OUT/hooke-tests.jar:$KLIB/kotlin-stdlib.jar:$CP")
export RUST_BACKTRACE=0
"${RUN[@]}" org.junit.runner.JUnitCore dev.hooke.test.SimulationTest
tested=$SECONDS
"${RUN[@]}" dev.hooke.test.BenchKt
echo "test-kotlin: ok (compile ${compiled}s, JUnit $((tested - compiled))s, bench $((SECONDS - tested))s)"
