#!/usr/bin/env bash
# The part of test-linux.sh that runs inside the Swift chroot, in /work/hooke-ios-core (a copy
# of the bindings, HookeCore, its tests, the app sources and the release library).
set -euo pipefail
cd /work/hooke-ios-core
W=$PWD
MAP="-Xcc -fmodule-map-file=$W/bindings/HookeFFI.modulemap"   # an absolute path (a relative one fails)
echo "test-ios-core: $(swiftc --version 2>&1 | head -1)"
mkdir -p build
# The generated bindings as module Hooke, as the Swift package builds them (target Hooke).
swiftc -swift-version 6 -module-name Hooke -parse-as-library -emit-library -emit-module \
    -emit-module-path build/Hooke.swiftmodule -o build/libHooke.so $MAP bindings/Hooke.swift -L lib -lhooke_ffi
# HookeCore: Foundation and Hooke only, Swift 6 language mode (strict concurrency), warnings are errors.
swiftc -swift-version 6 -warnings-as-errors -enable-testing -module-name HookeCore -parse-as-library -emit-library \
    -emit-module -emit-module-path build/HookeCore.swiftmodule -o build/libHookeCore.so -I build $MAP \
    core/*.swift -L build -lHooke -L lib -lhooke_ffi -Xlinker -rpath -Xlinker $W/build -Xlinker -rpath -Xlinker $W/lib
imports=$(grep -ho "^import [A-Za-z_]*" core/*.swift | sort -u | tr "\n" " ")
[[ $imports == "import Foundation import Hooke " ]] || { echo "test-ios-core: HookeCore imports $imports(only Foundation and Hooke allowed)"; exit 1; }
# The SwiftUI app: syntax only (SwiftUI, UIKit and Metal do not exist on Linux).
if compgen -G "app/*.swift" >/dev/null; then
    swiftc -parse app/*.swift
    echo "test-ios-core: app sources parse ($(ls app | wc -l) files; type-checked only by xcodebuild)"
fi
# Every renderer call of the app is in RendererDriver.swift (Foundation, Hooke, HookeCore):
# type-checked here against the bindings once they export the renderer.
RENDERER=()
if grep -q "^open class Renderer\b" bindings/Hooke.swift; then
    RENDERER=(-D HOOKE_RENDERER app/RendererDriver.swift app/RendererDriverTests.swift)
    echo "test-ios-core: the app's renderer calls (App/Sources/RendererDriver.swift) are compiled and tested"
else
    echo "test-ios-core: the bindings export no Renderer yet; RendererDriver.swift parsed only"
fi
# The test cases in Swift 5 mode (XCTest's allTests lists are not Sendable).
swiftc -swift-version 5 -o build/hooke-ios-core-tests -I build $MAP tests/*.swift "${RENDERER[@]}" \
    -L build -lHookeCore -lHooke -L lib -lhooke_ffi \
    -Xlinker -rpath -Xlinker $W/build -Xlinker -rpath -Xlinker $W/lib
# A Vulkan driver in the chroot (lavapipe), if one was installed there, gives the
# renderer and the GPU backends an adapter; otherwise their unavailable paths are tested.
for LVP in /usr/share/vulkan/icd.d/lvp_icd.json /usr/share/vulkan/icd.d/lvp_icd.x86_64.json; do
    if [[ -f $LVP ]]; then
        export WGPU_BACKEND=vulkan VK_ICD_FILENAMES=$LVP NODEVICE_SELECT=1
        echo "test-ios-core: GPU paths on lavapipe ($LVP)"
        break
    fi
done
build/hooke-ios-core-tests
