# The Android app: the JVM tests of its logic against the real library (as `make test` runs them
# on Linux), the native libraries and the APKs (`make android`), the Gradle unit tests, and an
# instrumented test on an emulator that opens the app, runs the 50x50 cloth on the threads
# backend and waits for its timings (app/src/androidTest).
name: android

on:
  push:
    paths: ["android-app/**", "rust/**", "shaders/**", "Cargo.*", "Makefile", ".github/workflows/android.yml"]
  pull_request:
    paths: ["android-app/**", "rust/**", "shaders/**", "Cargo.*", "Makefile", ".github/workflows/android.yml"]
  workflow_dispatch:

concurrency:
  group: android-${{ github.ref }}
  cancel-in-progress: true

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
      - uses: actions/upload-artifact@v4
        with:
          name: apks
          path: |
            android-app/app/build/outputs/apk/debug/app-debug.apk
            android-app/app/build/outputs/apk/androidTest/debug/app-debug-androidTest.apk
          if-no-files-found: error
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: core-test-reports
          path: android-app/core/build/reports/tests/
          if-no-files-found: ignore

  emulator:
    needs: build
    runs-on: ubuntu-latest
    timeout-minutes: 45
    steps:
      - uses: actions/download-artifact@v5
        with:
          name: apks
          path: apks
      - name: Enable KVM
        run: |
          echo 'KERNEL=="kvm", GROUP="kvm", MODE="0666", OPTIONS+="static_node=kvm"' | sudo tee /etc/udev/rules.d/99-kvm4all.rules
          sudo udevadm control --reload-rules
          sudo udevadm trigger --name-match=kvm
      - name: Instrumented test on an x86_64 emulator
        uses: reactivecircus/android-emulator-runner@v2
        with:
          api-level: 34
          arch: x86_64
          target: google_apis
          disable-animations: true
          emulator-options: -no-window -gpu swiftshader_indirect -no-snapshot -noaudio -no-boot-anim
          script: |
            adb install -r apks/debug/app-debug.apk
            adb install -r apks/androidTest/debug/app-debug-androidTest.apk
            adb shell am instrument -w -e class dev.hooke.app.ClothTimingsTest dev.hooke.app.test/androidx.test.runner.AndroidJUnitRunner | tee instrument.txt
            adb logcat -d -s hooke:* AndroidRuntime:E > logcat.txt || true
            grep -q "^OK (" instrument.txt
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: emulator-output
          path: |
            instrument.txt
            logcat.txt
          if-no-files-found: ignore
