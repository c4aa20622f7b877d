#!/usr/bin/env bash
# make ios: the Rust library for iOS as HookeFFI.xcframework (device arm64; simulator arm64 +
# x86_64 joined with lipo), the Swift bindings generated from the same sources into the
# HookeKit package, the Xcode project from project.yml (XcodeGen), and the app built for the
# simulator and for devices. macOS with Xcode only; elsewhere it says what is missing (exit 2).
#
# Usage: ios-app/scripts/build.sh [--xcframework-only]
# Env: DEVELOPMENT_TEAM (sign the device build; without it the device build is unsigned),
#      CARGO (default cargo).
set -euo pipefail
cd "$(dirname "$0")/../.."
REPO=$PWD
IOS=$REPO/ios-app
KIT=$IOS/HookeKit
CARGO=${CARGO:-cargo}
TARGET_DIR=${CARGO_TARGET_DIR:-$REPO/target}
ONLY_XCFRAMEWORK=false
[[ ${1:-} == --xcframework-only ]] && ONLY_XCFRAMEWORK=true

missing=()
if [[ $(uname -s) != Darwin ]]; then
    missing+=("macOS (this is $(uname -s); the iOS SDK, lipo and xcodebuild exist only there)")
else
    command -v xcodebuild >/dev/null && xcodebuild -version >/dev/null 2>&1 \
        || missing+=("Xcode (xcodebuild; install Xcode and run xcode-select -s /Applications/Xcode.app)")
    command -v lipo >/dev/null || missing+=("lipo (Xcode command line tools)")
    $ONLY_XCFRAMEWORK || command -v xcodegen >/dev/null || missing+=("XcodeGen (brew install xcodegen)")
fi
command -v "$CARGO" >/dev/null || missing+=("cargo (Rust from https://rustup.rs)")
command -v rustup >/dev/null || missing+=("rustup (to add the iOS targets)")
if ((${#missing[@]})); then
    echo "make ios: cannot build the iOS app here; missing:"
    printf '  - %s\n' "${missing[@]}"
    echo "What does run on Linux: make test-ios-core (HookeCore + the bindings with Linux Swift)."
    exit 2
fi

TARGETS=(aarch64-apple-ios aarch64-apple-ios-sim x86_64-apple-ios)
rustup target add "${TARGETS[@]}"

# The staticlib only, without the bindgen CLI (default feature) and with os_log.
# rustc prints the system libraries and frameworks the staticlib needs (native-static-libs):
# HookeKit/Package.swift's linkerSettings of target Hooke must cover them.
for t in "${TARGETS[@]}"; do
    echo "== libhooke_ffi.a for $t"
    "$CARGO" rustc --release -p hooke-ffi --lib --no-default-features --features oslog \
        --target "$t" --crate-type staticlib -- --print native-static-libs
done
OUT=$TARGET_DIR/ios
rm -rf "$OUT" && mkdir -p "$OUT/sim" "$OUT/headers" "$OUT/bindings"
lipo -create "$TARGET_DIR/aarch64-apple-ios-sim/release/libhooke_ffi.a" \
    "$TARGET_DIR/x86_64-apple-ios/release/libhooke_ffi.a" -output "$OUT/sim/libhooke_ffi.a"
lipo -info "$OUT/sim/libhooke_ffi.a"

# Bindings from the host build of the same sources (UniFFI checks at the first call that
# their checksums match the library's, so a stale Hooke.swift fails loudly, not silently).
echo "== Swift bindings"
"$CARGO" build --release -p hooke-ffi
HOST_LIB=$TARGET_DIR/release/libhooke_ffi.dylib
"$CARGO" run --release -q -p hooke-ffi --bin uniffi-bindgen -- generate --library "$HOST_LIB" \
    --language swift --no-format --out-dir "$OUT/bindings"
cp "$OUT/bindings/HookeFFI.h" "$OUT/headers/"
cp "$OUT/bindings/HookeFFI.modulemap" "$OUT/headers/module.modulemap"
cp "$OUT/bindings/Hooke.swift" "$KIT/Sources/Hooke/Hooke.swift"

echo "== HookeFFI.xcframework"
XCF=$KIT/Frameworks/HookeFFI.xcframework
rm -rf "$XCF" && mkdir -p "$KIT/Frameworks"
xcodebuild -create-xcframework \
    -library "$TARGET_DIR/aarch64-apple-ios/release/libhooke_ffi.a" -headers "$OUT/headers" \
    -library "$OUT/sim/libhooke_ffi.a" -headers "$OUT/headers" \
    -output "$XCF"
$ONLY_XCFRAMEWORK && { echo "make ios: $XCF and $KIT/Sources/Hooke/Hooke.swift ready"; exit 0; }

echo "== Xcode project (XcodeGen) and the app"
(cd "$IOS" && xcodegen generate --spec project.yml)
DERIVED=$IOS/build/DerivedData
xcodebuild build -project "$IOS/HookeApp.xcodeproj" -scheme HookeApp \
    -destination 'generic/platform=iOS Simulator' -derivedDataPath "$DERIVED" -quiet
if [[ -n ${DEVELOPMENT_TEAM:-} ]]; then
    xcodebuild build -project "$IOS/HookeApp.xcodeproj" -scheme HookeApp -destination 'generic/platform=iOS' \
        -derivedDataPath "$DERIVED" -allowProvisioningUpdates DEVELOPMENT_TEAM="$DEVELOPMENT_TEAM" -quiet
else
    echo "(no DEVELOPMENT_TEAM: the device build is compiled but not signed)"
    xcodebuild build -project "$IOS/HookeApp.xcodeproj" -scheme HookeApp -destination 'generic/platform=iOS' \
        -derivedDataPath "$DERIVED" CODE_SIGNING_ALLOWED=NO -quiet
fi
echo "make ios: ok. Open ios-app/HookeApp.xcodeproj, or run the tests as .github/workflows/ios.yml does."
