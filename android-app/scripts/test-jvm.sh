#!/usr/bin/env bash
# The app's logic that is not UI (android-app/core) on the JVM: compile its main and test
# sources together with the generated Kotlin bindings using kotlinc (no Gradle, no Android
# SDK), then run its JUnit 4 tests against the real release library through JNA.
#
# Usage: android-app/scripts/test-jvm.sh [LIB_DIR] [BINDINGS_DIR]
#        (defaults: target/release, target/bindings/kotlin; `make test-android-core` passes both)
# Env:   HOOKE_CACHE (default $HOME/.cache/hooke), KOTLIN_VERSION (default 2.4.20): the same
#        cached kotlinc as tests/kotlin/run.sh (scripts/kotlin-env.sh).
#
# On Debian-like Linux, kotlinc comes from npm and JNA/JUnit from apt (scripts/kotlin-env.sh).
# Elsewhere (macOS: libhooke_ffi.dylib, the system bash 3.2) kotlinc is the cached npm one, a
# `kotlinc` on PATH (brew install kotlin) or fetched from npm, and the jars are taken from
# Gradle's cache or the local Maven repository (one `./gradlew :core:test` fills Gradle's);
# without them the step is skipped with what to do.
set -euo pipefail
cd "$(dirname "$0")/../.."
LIB_DIR=$(cd "${1:-target/release}" && pwd)
BINDINGS=${2:-target/bindings/kotlin}
CORE=android-app/core/src
PAPER_JSON=rust/hooke-paper/hong2016-tables.json
OUT=target/android-core-tests
SECONDS=0
say() { echo "test-android-core: $*"; }

case $(uname -s) in
    Darwin) LIB=libhooke_ffi.dylib ;;
    *) LIB=libhooke_ffi.so ;;
esac
[[ -f $LIB_DIR/$LIB ]] || { say "$LIB_DIR/$LIB missing (make bindings builds it; on macOS android-app/scripts/build.sh does)"; exit 1; }
[[ -n $(find "$BINDINGS" -name '*.kt' 2>/dev/null) ]] || { say "no bindings in $BINDINGS (make bindings)"; exit 1; }
[[ -f $PAPER_JSON ]] || { say "$PAPER_JSON missing"; exit 1; }

# The newest of the jars named $1 (e.g. 'jna-[0-9]*.jar') under Gradle's cache and the local
# Maven repository, if any.
find_jar() {
    local roots=() r
    for r in "${GRADLE_USER_HOME:-$HOME/.gradle}/caches/modules-2/files-2.1" "$HOME/.m2/repository"; do
        [[ -d $r ]] && roots+=("$r")
    done
    (( ${#roots[@]} )) || return 0
    find "${roots[@]}" -name "$1" ! -name '*-sources.jar' ! -name '*-javadoc.jar' 2>/dev/null | sort | tail -1
}

if [[ -f /usr/share/java/jna.jar ]] || command -v apt-get >/dev/null; then
    # kotlinc, JNA and JUnit (KOTLIN_HOME, KLIB, CP), shared with tests/kotlin/run.sh.
    source scripts/kotlin-env.sh
else
    CACHE=${HOOKE_CACHE:-$HOME/.cache/hooke}
    KOTLIN_VERSION=${KOTLIN_VERSION:-2.4.20}
    KOTLIN_HOME=$CACHE/kotlin-compiler-$KOTLIN_VERSION
    if [[ ! -x $KOTLIN_HOME/bin/kotlinc-jvm ]]; then
        if kc=$(command -v kotlinc-jvm || command -v kotlinc); then
            # Homebrew's bin/kotlinc is a link into libexec/bin.
            while [[ -L $kc ]]; do
                link=$(readlink "$kc")
                [[ $link == /* ]] && kc=$link || kc=$(dirname "$kc")/$link
            done
            KOTLIN_HOME=$(cd "$(dirname "$kc")/.." && pwd)
            KOTLIN_VERSION=$("$KOTLIN_HOME/bin/kotlinc-jvm" -version 2>&1 | sed -n 's/.*kotlinc-jvm \([0-9.]*\).*/\1/p')
        elif command -v npm >/dev/null; then
            say "fetching kotlin-compiler@$KOTLIN_VERSION from npm into $KOTLIN_HOME"
            mkdir -p "$CACHE"
            tmp=$(mktemp -d "$CACHE/kotlin.XXXXXX")
            (cd "$tmp" && npm pack --silent "kotlin-compiler@$KOTLIN_VERSION" >/dev/null && tar xzf kotlin-compiler-*.tgz)
            chmod +x "$tmp"/package/bin/*
            rm -rf "$KOTLIN_HOME" && mv "$tmp/package" "$KOTLIN_HOME" && rm -rf "$tmp"
        else
            say "skipped: no kotlinc (brew install kotlin, or npm to fetch kotlin-compiler@$KOTLIN_VERSION)"
            exit 0
        fi
    fi
    command -v java >/dev/null && java -version >/dev/null 2>&1 ||
        { say "skipped: no Java runtime (e.g. brew install --cask temurin@17)"; exit 0; }
    KLIB=$KOTLIN_HOME/lib
    JNA=$(find_jar 'jna-[0-9]*.jar')
    JUNIT=$(find_jar 'junit-4.*.jar')
    HAMCREST=$(find_jar 'hamcrest-core-*.jar')
    if [[ -z $JNA || -z $JUNIT || -z $HAMCREST ]]; then
        say "skipped: JNA, JUnit 4 and hamcrest-core jars not found in Gradle's cache or ~/.m2"
        say "  (run \`./gradlew :core:test\` in android-app once, or mvn dependency:get for"
        say "  net.java.dev.jna:jna, junit:junit:4.13.2 and org.hamcrest:hamcrest-core:1.3, then rerun)"
        exit 0
    fi
    CP=$JNA:$JUNIT:$HAMCREST:$KLIB/kotlin-test.jar:$KLIB/kotlin-test-junit.jar
fi
rm -rf "$OUT" && mkdir -p "$OUT/resources"
# The paper's tables: the one JSON file `hooke paper` embeds, a classpath resource here as in Gradle.
cp "$PAPER_JSON" "$OUT/resources/"
DIRS=("$CORE/main/kotlin" "$CORE/test/kotlin" "$CORE/renderer/kotlin" "$CORE/rendererTest/kotlin")
# No mapfile: macOS's bash is 3.2.
SOURCES=()
while IFS= read -r f; do SOURCES+=("$f"); done < <(find "$BINDINGS" "${DIRS[@]}" -name '*.kt' | sort)
TESTS=()
while IFS= read -r c; do TESTS+=("$c"); done < <(find "${DIRS[@]}" -name '*Test.kt' -exec grep -ohE '^class [A-Za-z]+Test([^A-Za-z0-9_]|$)' {} + |
    awk '{sub(/[^A-Za-z0-9_]$/, "", $2); print "dev.hooke.core." $2}' | sort)
say "compiling ${#SOURCES[@]} Kotlin files (bindings, :core main and test) with kotlinc $KOTLIN_VERSION"
"$KOTLIN_HOME/bin/kotlinc-jvm" -nowarn -cp "$CP" -d "$OUT/android-core-tests.jar" "${SOURCES[@]}"
compiled=$SECONDS

# No panic backtraces in the expected-error tests; Mesa: no display probing (as the Makefile sets).
export RUST_BACKTRACE=0 NODEVICE_SELECT=1
say "running ${#TESTS[@]} JUnit classes against $LIB_DIR/$LIB"
java -Djna.library.path="$LIB_DIR" -cp "$OUT/android-core-tests.jar:$OUT/resources:$KLIB/kotlin-stdlib.jar:$CP" \
    dev.hooke.core.RunTestsKt "${TESTS[@]}"
say "ok (compile ${compiled}s, JUnit $((SECONDS - compiled))s)"
