# Sourced by the JVM test scripts (tests/kotlin/run.sh, android-app/scripts/test-jvm.sh):
# kotlinc from the npm package kotlin-compiler (cached in $HOOKE_CACHE, default ~/.cache/hooke),
# JNA and JUnit 4 from Debian. Sets KOTLIN_HOME, KLIB (its jars) and CP (the test classpath);
# `say` must be defined by the caller.
CACHE=${HOOKE_CACHE:-$HOME/.cache/hooke}
KOTLIN_VERSION=${KOTLIN_VERSION:-2.4.20}
KOTLIN_HOME=$CACHE/kotlin-compiler-$KOTLIN_VERSION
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
    apt-get install -y -q libjna-java junit4 >/dev/null ||
        { apt-get update -q >/dev/null && apt-get install -y -q libjna-java junit4 >/dev/null; }
fi
command -v java >/dev/null || { say "java not found (apt-get install default-jdk-headless)"; exit 1; }
KLIB=$KOTLIN_HOME/lib
CP=$JARS/jna.jar:$JARS/junit4.jar:$JARS/hamcrest.jar:$KLIB/kotlin-test.jar:$KLIB/kotlin-test-junit.jar
