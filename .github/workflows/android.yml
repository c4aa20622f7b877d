# The Android app: the JVM tests of its logic against the real library (as `make test` runs them
# on Linux), the native libraries and the APKs (`make android`), the Gradle unit tests, and an
# instrumented test on an emulator that opens the app, runs the 50x50 cloth on the threads
# backend and waits for its timings (app/src/androidTest).
name: android

# Only what the app is built from starts it (paths is an allow-list): a change to README.md,
# docs/, the other workflows or any other Markdown file does not.
on:
  push:
    paths: ["android-app/**", "rust/**", "shaders/**", "Cargo.*", "Makefile", "scripts/kotlin-env.sh", ".github/workflows/android.yml", "!**/*.md"]
  pull_request:
    paths: ["android-app/**", "rust/**", "shaders/**", "Cargo.*", "Makefile", "scripts/kotlin-env.sh", ".github/workflows/android.yml", "!**/*.md"]
  workflow_dispatch:

# A newer push to a branch or pull request cancels its older run; on main every run finishes.
concurrency:
  group: android-${{ github.ref }}
  cancel-in-progress: ${{ github.ref != 'refs/heads/main' }}

jobs:
  build:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v5
      - uses: actions/setup-java@v5
        with:
          distribution: temurin
          java-version: "17"
      - uses: dtolnay/rust-toolchain@stable
        with:
          targets: aarch64-linux-android,armv7-linux-androideabi,x86_64-linux-android
      - uses: Swatinem/rust-cache@v2
      - uses: gradle/actions/setup-gradle@v5
        with:
          gradle-version: "9.6.0"
      - name: Tools (cargo-ndk; JNA and JUnit 4 for the kotlinc tests)
        run: |
          cargo install cargo-ndk --locked
          sudo apt-get update -q
          sudo apt-get install -y -q libjna-java junit4
      - name: The app's logic on the JVM against the release library (make test-android-core)
        run: make test-android-core
      - name: Libraries, bindings, APKs and the Gradle unit tests (make android)
        run: |
          # The runner image ships the SDK (ANDROID_HOME) and NDKs (ANDROID_NDK_LATEST_HOME).
          export ANDROID_NDK_HOME=${ANDROID_NDK_LATEST_HOME:-$ANDROID_NDK_HOME}
          bash android-app/scripts/build.sh :core:test assembleDebug assembleDebugAndroidTest
      - uses: actions/upload-artifact@v6
        with:
          name: apks
          path: |
            android-app/app/build/outputs/apk/debug/app-debug.apk
            android-app/app/build/outputs/apk/androidTest/debug/app-debug-androidTest.apk
          if-no-files-found: error
      - uses: actions/upload-artifact@v6
        if: always()
        with:
          name: core-test-reports
          path: android-app/core/build/reports/tests/
          if-no-files-found: ignore

  emulator:
    needs: build
    runs-on: ubuntu-latest
    timeout-minutes: 45
    env:
      # The emulator's system image; the AVD cache below is keyed on them.
      API_LEVEL: "34"
      ARCH: x86_64
      TARGET: google_apis
    steps:
      - uses: actions/download-artifact@v7
        with:
          name: apks
          path: apks
      - name: Enable KVM
        run: |
          echo 'KERNEL=="kvm", GROUP="kvm", MODE="0666", OPTIONS+="static_node=kvm"' | sudo tee /etc/udev/rules.d/99-kvm4all.rules
          sudo udevadm control --reload-rules
          sudo udevadm trigger --name-match=kvm
      # The AVD with a booted snapshot, made once per image (android-emulator-runner's caching
      # recipe): a cache hit boots from the snapshot instead of cold-booting a new AVD.
      - name: AVD cache
        id: avd-cache
        uses: actions/cache@v5
        with:
          path: |
            ~/.android/avd/*
            ~/.android/adb*
          key: avd-${{ env.API_LEVEL }}-${{ env.ARCH }}-${{ env.TARGET }}
      - name: Create the AVD and its snapshot (cache miss)
        if: steps.avd-cache.outputs.cache-hit != 'true'
        uses: reactivecircus/android-emulator-runner@v2
        with:
          api-level: ${{ env.API_LEVEL }}
          arch: ${{ env.ARCH }}
          target: ${{ env.TARGET }}
          force-avd-creation: false
          emulator-options: -no-window -gpu swiftshader_indirect -noaudio -no-boot-anim -camera-back none
          disable-animations: false
          script: echo "AVD and snapshot made for the cache"
      # The GPU path is tested only where it can run: on the JVM and in Linux Swift against
      # lavapipe (make test), and on the iOS simulator's Metal (ios.yml). Here the emulator's
      # software Vulkan (SwiftShader) can crash inside the driver while wgpu probes it, and a
      # native crash kills the app process (it is no Rust panic the library could catch), so the
      # app is started with WGPU_BACKEND=none: wgpu enables no backend, the probe finds no
      # adapter, and the app lists gpu and gpu-hybrid as unavailable (and does not draw) while the
      # CPU backends run and are timed. The debug app is started with it through the wrap.<package>
      # property, which the zygote prefixes to a debuggable app's command line.
      - name: Instrumented test on an x86_64 emulator (CPU backends; GPU probing off)
        uses: reactivecircus/android-emulator-runner@v2
        with:
          api-level: ${{ env.API_LEVEL }}
          arch: ${{ env.ARCH }}
          target: ${{ env.TARGET }}
          force-avd-creation: false
          disable-animations: true
          emulator-options: -no-window -gpu swiftshader_indirect -no-snapshot-save -noaudio -no-boot-anim -camera-back none
          script: |
            adb install -r apks/debug/app-debug.apk
            adb install -r apks/androidTest/debug/app-debug-androidTest.apk
            adb shell setprop wrap.dev.hooke.app WGPU_BACKEND=none
            adb logcat -c || true
            adb shell am instrument -w -e class dev.hooke.app.ClothTimingsTest dev.hooke.app.test/androidx.test.runner.AndroidJUnitRunner | tee instrument.txt
            adb logcat -d -s hooke:* AndroidRuntime:E DEBUG:F libc:F > logcat.txt || true
            grep -q "^OK (" instrument.txt
      - name: The library saw no GPU backend
        run: |
          # Its probe logs "no GPU for the FFI: ... backends Backends(0x0)" when WGPU_BACKEND=none took effect.
          if grep -q "no GPU for the FFI.*Backends(0x0)" logcat.txt; then
            echo "GPU probing was off in the app process"
          else
            echo "::warning::logcat has no 'no GPU for the FFI ... Backends(0x0)' line: WGPU_BACKEND=none may not have reached the app (wrap.dev.hooke.app)"
          fi
      - uses: actions/upload-artifact@v6
        if: always()
        with:
          name: emulator-output
          path: |
            instrument.txt
            logcat.txt
          if-no-files-found: ignore
