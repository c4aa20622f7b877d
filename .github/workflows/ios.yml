# The iOS app on a macOS runner: make ios builds HookeFFI.xcframework (device + simulator
# slices), the Swift bindings and the app; then HookeKit's unit tests, the app's unit tests
# and its UI tests (XCUITest: cloth 50x50 on the threads backend shows timings; the smallest
# row of Table 1) run on an iOS simulator chosen at run time from
# `xcrun simctl list devices available`.
name: iOS

on:
  push:
    branches: [main]
  pull_request:
  workflow_dispatch:

concurrency:
  group: ios-${{ github.ref }}
  cancel-in-progress: true

jobs:
  simulator:
    runs-on: macos-15
    timeout-minutes: 75
    env:
      CARGO_TERM_COLOR: always
      RUST_BACKTRACE: "0"
    steps:
      - uses: actions/checkout@v4

      - name: Rust with the iOS targets
        run: |
          rustup toolchain install stable --profile minimal
          rustup target add aarch64-apple-ios aarch64-apple-ios-sim x86_64-apple-ios

      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            ~/.cargo/git
            target
          key: ios-cargo-${{ hashFiles('Cargo.lock') }}

      - name: XcodeGen
        run: brew install xcodegen

      - name: make ios (xcframework, bindings, app for simulator and device)
        run: make ios

      - name: Pick a simulator
        id: sim
        run: |
          xcrun simctl list devices available
          udid=$(bash ios-app/scripts/pick-simulator.sh)
          echo "udid=$udid" >> "$GITHUB_OUTPUT"
          xcrun simctl boot "$udid" || true

      - name: HookeKit unit tests (HookeCore against the real library, on the simulator)
        working-directory: ios-app/HookeKit
        run: |
          xcodebuild -list
          scheme=$(xcodebuild -list -json | python3 -c 'import json,sys; s=json.load(sys.stdin)["workspace"]["schemes"]; print("HookeKit-Package" if "HookeKit-Package" in s else "HookeKit")' || echo HookeKit)
          xcodebuild test -scheme "$scheme" -destination "id=${{ steps.sim.outputs.udid }}" \
            -derivedDataPath ../build/PackageDerivedData

      - name: App unit and UI tests (XCUITest)
        run: |
          xcodebuild test -project ios-app/HookeApp.xcodeproj -scheme HookeApp \
            -destination "id=${{ steps.sim.outputs.udid }}" -derivedDataPath ios-app/build/DerivedData \
            -resultBundlePath ios-app/build/HookeApp.xcresult

      - name: Test results
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: ios-test-results
          path: ios-app/build/HookeApp.xcresult
          if-no-files-found: ignore
