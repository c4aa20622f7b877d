# The iOS app on a macOS runner: make ios builds HookeFFI.xcframework (device + simulator
# slices), the Swift bindings and the app; then HookeKit's unit tests, the app's unit tests
# and its UI tests (XCUITest: cloth 50x50 on the threads backend shows timings; the smallest
# row of Table 1) run on an iOS simulator chosen at run time from
# `xcrun simctl list devices available`.
name: iOS

# Only what the app is built from starts it (paths is an allow-list): a change to README.md,
# docs/, the other workflows or any other Markdown file does not.
on:
  push:
    branches: [main]
    paths: ["ios-app/**", "rust/**", "shaders/**", "Cargo.*", "Makefile", ".github/workflows/ios.yml", "!**/*.md"]
  pull_request:
    paths: ["ios-app/**", "rust/**", "shaders/**", "Cargo.*", "Makefile", ".github/workflows/ios.yml", "!**/*.md"]
  workflow_dispatch:

# A newer push to a branch or pull request cancels its older run; on main every run finishes.
concurrency:
  group: ios-${{ github.ref }}
  cancel-in-progress: ${{ github.ref != 'refs/heads/main' }}

jobs:
  simulator:
    runs-on: macos-15
    timeout-minutes: 75
    env:
      CARGO_TERM_COLOR: always
      RUST_BACKTRACE: "0"
    steps:
      - uses: actions/checkout@v5

      - name: Rust with the iOS targets
        run: |
          rustup toolchain install stable --profile minimal
          rustup target add aarch64-apple-ios aarch64-apple-ios-sim x86_64-apple-ios

      - uses: actions/cache@v5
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

      # Xcode names the package's scheme HookeKit-Package when it makes one for the whole package,
      # else HookeKit. -only-testing makes the run fail unless that scheme's test action holds
      # HookeCoreTests, and the log must show its suite passing: a scheme without the tests
      # cannot pass as a green step.
      - name: HookeKit unit tests (HookeCoreTests against the real library, on the simulator)
        working-directory: ios-app/HookeKit
        run: |
          xcodebuild -list
          scheme=$(xcodebuild -list -json | python3 -c 'import json,sys; s=json.load(sys.stdin)["workspace"]["schemes"]; print("HookeKit-Package" if "HookeKit-Package" in s else "HookeKit")' || echo HookeKit)
          set -o pipefail
          mkdir -p ../build
          xcodebuild test -scheme "$scheme" -destination "id=${{ steps.sim.outputs.udid }}" \
            -only-testing:HookeCoreTests -parallel-testing-enabled NO \
            -derivedDataPath ../build/PackageDerivedData 2>&1 | tee ../build/hookekit-test.log
          grep -q "Test Suite 'HookeCoreTests.xctest' passed" ../build/hookekit-test.log

      - name: App unit and UI tests (XCUITest)
        run: |
          xcodebuild test -project ios-app/HookeApp.xcodeproj -scheme HookeApp \
            -destination "id=${{ steps.sim.outputs.udid }}" -derivedDataPath ios-app/build/DerivedData \
            -resultBundlePath ios-app/build/HookeApp.xcresult

      - name: Test results
        if: always()
        uses: actions/upload-artifact@v6
        with:
          name: ios-test-results
          path: ios-app/build/HookeApp.xcresult
          if-no-files-found: ignore
