#!/usr/bin/env bash
# The app's logic that is not UI (android-app/core) on the JVM on Linux: compile its main and
# test sources together with the generated Kotlin bindings using kotlinc (no Gradle, no Android
# SDK), then run its JUnit 4 tests against the real release library through JNA.
#
# Usage: android-app/scripts/test-jvm.sh [LIB_DIR] [BINDINGS_DIR]
#        (defaults: target/release, target/bindings/kotlin; `make test-android-core` passes both)
# Env:   HOOKE_CACHE (default $HOME/.cache/hooke), KOTLIN_VERSION (default 2.4.20): the same
#        cached kotlinc as tests/kotlin/run.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
LIB_DIR=$(realpath "${1:-target/release}")
BINDINGS=${2:-target/bindings/kotlin}
CACHE=${HOOKE_CACHE:-$HOME/.cache/hooke}
KOTLIN_VERSION=${KOTLIN_VERSION:-2.4.20}
KOTLIN_HOME=$CACHE/kotlin-compiler-$KOTLIN_VERSION
CORE=android-app/core/src
PAPER_JSON=rust/hooke-cli/src/hong2016-tables.json
OUT=target/android-core-tests
SECONDS=0
say() { echo "test-android-core: $*"; }

[[ -f $LIB_DIR/libhooke_ffi.so ]] || { say "$LIB_DIR/libhooke_ffi.so missing (make bindings builds it)"; exit 1; }
[[ -n $(find "$BINDINGS" -name '*.kt' 2>/dev/null) ]] || { say "no bindings in $BINDINGS (make bindings)"; exit 1; }
[[ -f $PAPER_JSON ]] || { say "$PAPER_JSON missing"; exit 1; }

if [[ ! -x $KOTLIN_HOME/bin/kotlinc-jvm ]]; then
    command -v npm >/dev/null || { say "npm not found (needed once to fetch kotlin-compiler@$KOTLIN_VERSION)"; exit 1; }
    say "fetching kotlin-compiler@$KOTLIN_VERSION from npm into $KOTLIN_HOME"
    mkdir -p "$CACHE"
    tmp=$(mktemp -d "$CACHE/kotlin.XXXXXX")
    (cd "$tmp" && npm pack --silent "kotlin-compiler@$KOTLIN_VERSION" >/dev/null && tar xzf kotlin-compiler-*.tgz)
    chmod +x "$tmp"/package/bin/*
    rm -rf "$KOTLIN_HOME" && mv "$tmp/package" "$KOTLIN_HOME" && rm -rf "$tmp"
fi
JARS=/usr/share/java
if [[ ! -f $JARS/jna.jar || ! -f $JARS/junit4.jar || ! -f $JARS/hamcrest.jar ]]; then
    say "installing JNA and JUnit 4 (apt-get install libjna-java junit4)"
    apt-get install -y -q libjna-java junit4 >/dev/null || { apt-get update -q >/dev/null && apt-get install -y -q libjna-java junit4 >/dev/null; }
fi
command -v java >/dev/null || { say "java not found (apt-get install default-jdk-headless)"; exit 1; }

KLIB=$KOTLIN_HOME/lib
CP=$JARS/jna.jar:$JARS/junit4.jar:$JARS/hamcrest.jar:$KLIB/kotlin-test.jar:$KLIB/kotlin-test-junit.jar
rm -rf "$OUT" && mkdir -p "$OUT/resources"
# The paper's tables: the one JSON file `hooke paper` embeds, a classpath resource here as in Gradle.
cp "$PAPER_JSON" "$OUT/resources/"
DIRS=("$CORE/main/kotlin" "$CORE/test/kotlin")
# The renderer's driver (and its offscreen tests) once the bindings export Renderer.
if grep -rq --include='*.kt' '^open class Renderer\b' "$BINDINGS"; then
    DIRS+=("$CORE/renderer/kotlin" "$CORE/rendererTest/kotlin")
else
    say "the bindings have no Renderer yet: RendererDriver and its tests left out"
fi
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
