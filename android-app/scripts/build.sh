#!/usr/bin/env bash
# make android: the Android app from scratch, where the Android tools are installed.
#
#  1. checks for the Android SDK (ANDROID_HOME), the NDK (ANDROID_NDK_HOME, or the newest one in
#     $ANDROID_HOME/ndk), cargo-ndk, Java 17+ and Gradle 9.6+ (./gradlew or gradle); if any is
#     missing it says which and how to get it, and exits 2;
#  2. builds rust/hooke-ffi (--no-default-features: no bindgen CLI in the app) for arm64-v8a,
#     armeabi-v7a and x86_64 with cargo-ndk into hooke/src/main/jniLibs, linked for 16 KB pages
#     (-Wl,-z,max-page-size=16384), and checks the alignment of every LOAD segment;
#  3. generates the Kotlin bindings from the arm64 library into hooke/src/generated/uniffi (for
#     :hooke), and from the host library into target/bindings/kotlin (for :core's tests);
#  4. assembles the debug APK (gradle assembleDebug); extra arguments replace that task list,
#     e.g. `build.sh :core:test assembleDebug assembleDebugAndroidTest`.
#
# Env: HOOKE_ANDROID_API (minimum API level the libraries link against, default 26 = minSdk).
#
# Runs on Linux and macOS (the system bash 3.2 there: no mapfile, no `sort -V`); the host
# library the :core tests load is libhooke_ffi.so or libhooke_ffi.dylib.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
APP=$ROOT/android-app
JNI=$APP/hooke/src/main/jniLibs
GEN=$APP/hooke/src/generated/uniffi
API=${HOOKE_ANDROID_API:-26}
ABIS=(arm64-v8a armeabi-v7a x86_64)
TRIPLES=(aarch64-linux-android armv7-linux-androideabi x86_64-linux-android)
GRADLE_VERSION=$(sed -n 's/.*gradle-\([0-9.]*\)-bin\.zip/\1/p' "$APP/gradle/wrapper/gradle-wrapper.properties")
export PATH=$HOME/.cargo/bin:$PATH
say() { echo "make android: $*"; }
HOST_OS=$(uname -s)
case $HOST_OS in
    Darwin) HOST_LIB_EXT=dylib ;;
    *) HOST_LIB_EXT=so ;;
esac

# Whether version $1 >= $2 (dotted numbers; BSD sort has no -V).
version_ge() {
    local IFS=.
    local -a a=($1) b=($2)
    local i n=${#a[@]}
    (( ${#b[@]} > n )) && n=${#b[@]}
    for ((i = 0; i < n; i++)); do
        local x=${a[i]:-0} y=${b[i]:-0}
        x=${x%%[!0-9]*} y=${y%%[!0-9]*}
        (( 10#${x:-0} > 10#${y:-0} )) && return 0
        (( 10#${x:-0} < 10#${y:-0} )) && return 1
    done
    return 0
}

# 1. What is missing, all of it at once.
missing=()
SDK=${ANDROID_HOME:-${ANDROID_SDK_ROOT:-}}
# Where Android Studio puts the SDK when neither variable is set.
if [[ -z $SDK ]]; then
    for d in "$HOME/Library/Android/sdk" "$HOME/Android/Sdk"; do
        [[ -d $d ]] && { SDK=$d; break; }
    done
fi
if [[ -z $SDK || ! -d $SDK ]]; then
    missing+=("the Android SDK: set ANDROID_HOME to it (Android Studio's SDK Manager, or the command-line tools + sdkmanager \"platforms;android-36\" \"build-tools;36.0.0\")")
fi
NDK=${ANDROID_NDK_HOME:-${ANDROID_NDK_ROOT:-}}
if [[ -z $NDK && -n $SDK && -d $SDK/ndk ]]; then
    for d in "$SDK"/ndk/*/; do
        [[ -d $d ]] || continue
        d=${d%/}
        if [[ -z $NDK ]] || version_ge "${d##*/}" "${NDK##*/}"; then NDK=$d; fi
    done
fi
if [[ -z $NDK || ! -d $NDK/toolchains/llvm ]]; then
    missing+=("the Android NDK: set ANDROID_NDK_HOME (or install one into \$ANDROID_HOME/ndk: sdkmanager \"ndk;28.2.13676358\")")
fi
command -v cargo >/dev/null || missing+=("cargo: install Rust with rustup (https://rustup.rs)")
command -v cargo-ndk >/dev/null || missing+=("cargo-ndk: cargo install cargo-ndk")
java_major=0
# macOS: the JDK that java_home names, when JAVA_HOME is not set (/usr/bin/java is only a stub).
if [[ $HOST_OS == Darwin && -z ${JAVA_HOME:-} && -x /usr/libexec/java_home ]]; then
    if jh=$(/usr/libexec/java_home -v 17+ 2>/dev/null); then
        export JAVA_HOME=$jh PATH=$jh/bin:$PATH
    fi
fi
if command -v java >/dev/null; then
    java_major=$(java -version 2>&1 | sed -n 's/.*version "\([0-9]*\).*/\1/p' | head -1)
fi
if (( ${java_major:-0} < 17 )); then
    if [[ $HOST_OS == Darwin ]]; then
        missing+=("Java 17 or newer (found ${java_major:-none}): e.g. brew install --cask temurin@17, or the JDK inside Android Studio (JAVA_HOME=\"/Applications/Android Studio.app/Contents/jbr/Contents/Home\")")
    else
        missing+=("Java 17 or newer (found ${java_major:-none}): e.g. apt-get install openjdk-17-jdk-headless, or set JAVA_HOME")
    fi
fi
GRADLE=()
if [[ -x $APP/gradlew ]]; then
    GRADLE=("$APP/gradlew")
elif command -v gradle >/dev/null; then
    found=$(gradle --version 2>/dev/null | sed -n 's/^Gradle \([0-9.]*\).*/\1/p')
    if [[ -n $found ]] && version_ge "$found" "$GRADLE_VERSION"; then
        GRADLE=(gradle)
    else
        missing+=("Gradle $GRADLE_VERSION or newer (found $found): with it, or any Gradle, run \`gradle wrapper --gradle-version $GRADLE_VERSION\` in android-app/")
    fi
else
    missing+=("Gradle $GRADLE_VERSION: install it, or run \`gradle wrapper --gradle-version $GRADLE_VERSION\` in android-app/ with any Gradle to get ./gradlew")
fi
if (( ${#missing[@]} )); then
    say "cannot build the app here; missing:"
    printf '  - %s\n' "${missing[@]}"
    say "(the app's logic is still compiled and tested on the JVM without these: make test-android-core)"
    exit 2
fi
export ANDROID_HOME=$SDK ANDROID_NDK_HOME=$NDK
say "SDK $SDK, NDK $NDK, Java $java_major, ${GRADLE[*]}"

# 2. The libraries, 16 KB page aligned (only the Android targets get the flag, not build scripts).
rustup target add "${TRIPLES[@]}"
for t in "${TRIPLES[@]}"; do
    var=CARGO_TARGET_$(echo "$t" | tr 'a-z-' 'A-Z_')_RUSTFLAGS
    export "$var=${!var:-} -C link-arg=-Wl,-z,max-page-size=16384"
done
mkdir -p "$JNI"
ndk_args=()
for abi in "${ABIS[@]}"; do ndk_args+=(-t "$abi"); done
cargo ndk "${ndk_args[@]}" --platform "$API" -o "$JNI" build --release -p hooke-ffi --no-default-features
READELF=$(ls "$NDK"/toolchains/llvm/prebuilt/*/bin/llvm-readelf 2>/dev/null | head -1)
for abi in "${ABIS[@]}"; do
    lib=$JNI/$abi/libhooke_ffi.so
    [[ -f $lib ]] || { say "cargo ndk wrote no $lib"; exit 1; }
    if [[ -n $READELF ]]; then
        # Every LOAD segment's alignment (last column) must be at least 2**14.
        bad=$("$READELF" -lW "$lib" | awk '$1 == "LOAD" { print $NF }' | while read -r a; do (( a < 16384 )) && echo "$a"; done || true)
        [[ -z $bad ]] || { say "$lib has LOAD segments aligned to $bad, not 16 KB"; exit 1; }
    fi
    say "$abi: $(du -h "$lib" | cut -f1) $lib${READELF:+ (16 KB aligned)}"
done

# 3. Bindings: from the arm64 library for :hooke (the Android-only exports included), and the
#    host ones for :core from the host library (what `make bindings` writes on Linux, done here
#    so that the library's name fits the host: .dylib on macOS).
rm -rf "$GEN"
cargo run --release -q -p hooke-ffi --bin uniffi-bindgen -- generate \
    --library "$JNI/arm64-v8a/libhooke_ffi.so" --language kotlin --no-format --out-dir "$GEN"
cargo build --release -p hooke-ffi
HOST_LIB=$ROOT/${CARGO_TARGET_DIR:-target}/release/libhooke_ffi.$HOST_LIB_EXT
[[ -f $HOST_LIB ]] || { say "cargo wrote no $HOST_LIB"; exit 1; }
rm -rf "$ROOT/target/bindings/kotlin"
cargo run --release -q -p hooke-ffi --bin uniffi-bindgen -- generate \
    --library "$HOST_LIB" --language kotlin --no-format --out-dir "$ROOT/target/bindings/kotlin"
say "bindings: $(find "$GEN" -name '*.kt' | wc -l | tr -d ' ') file(s) in $GEN; host ones from $HOST_LIB"

# 4. The APK.
tasks=("$@")
(( ${#tasks[@]} )) || tasks=(assembleDebug)
(cd "$APP" && "${GRADLE[@]}" "${tasks[@]}")
apk=$APP/app/build/outputs/apk/debug/app-debug.apk
[[ -f $apk ]] && say "APK: $apk (adb install -r $apk)"
say "ok"
