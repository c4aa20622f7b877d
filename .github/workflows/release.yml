# A version tag (v1.2.3) makes a GitHub release with the two libraries an app consumes:
#  - Android: the :hooke module as an AAR, published with maven-publish (scripts/release/
#    android-publish.gradle) as dev.hooke:hooke and dev.hooke:core into a local Maven repository
#    directory, zipped: hooke-maven-<version>.zip (the README shows the Gradle lines);
#  - iOS: HookeFFI.xcframework.zip (device arm64; simulator arm64 + x86_64) with its SwiftPM
#    checksum, and the generated Hooke.swift the xcframework goes with (the README shows the
#    .binaryTarget(url:checksum:) lines).
# The builds are those of `make android` (android-app/scripts/build.sh) and `make ios`
# (ios-app/scripts/build.sh --xcframework-only).
name: release

on:
  push:
    tags: ["v*"]

# Two tags pushed together both finish.
concurrency:
  group: release-${{ github.ref }}
  cancel-in-progress: false

permissions:
  contents: read

jobs:
  android:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v5
      - uses: actions/setup-java@v5
        with:
          distribution: temurin
          java-version: "17"
      - uses: dtolnay/rust-toolchain@stable
        with:
          targets: aarch64-linux-android,armv7-linux-androideabi,x86_64-linux-android
      - uses: gradle/actions/setup-gradle@v5
        with:
          gradle-version: "9.6.0"
      - name: cargo-ndk
        run: cargo install cargo-ndk --locked
      - name: Libraries, bindings, and the Maven publication of :hooke and :core
        run: |
          version=${GITHUB_REF_NAME#v}
          repo=$RUNNER_TEMP/hooke-maven
          export ANDROID_NDK_HOME=${ANDROID_NDK_LATEST_HOME:-$ANDROID_NDK_HOME}
          # build.sh builds the jniLibs (16 KB pages, checked) and the bindings, then runs Gradle
          # with these arguments in place of its default task.
          bash android-app/scripts/build.sh --init-script "$GITHUB_WORKSPACE/scripts/release/android-publish.gradle" \
            "-PhookeVersion=$version" "-PhookeMavenRepo=$repo" publishAllPublicationsToReleaseRepository
          # The AAR must carry the library for every ABI.
          aar=$(find "$repo/dev/hooke/hooke/$version" -name "hooke-$version.aar")
          for abi in arm64-v8a armeabi-v7a x86_64; do
            unzip -l "$aar" | grep -q "jni/$abi/libhooke_ffi.so" || { echo "::error::$aar has no jni/$abi/libhooke_ffi.so"; exit 1; }
          done
          test -f "$repo/dev/hooke/core/$version/core-$version.jar"
          mkdir -p dist
          (cd "$repo" && zip -qr "$GITHUB_WORKSPACE/dist/hooke-maven-$version.zip" dev)
          cp "$aar" dist/
          unzip -l "dist/hooke-maven-$version.zip"
      - uses: actions/upload-artifact@v6
        with:
          name: android-release
          path: dist/*
          if-no-files-found: error

  ios:
    runs-on: macos-15
    timeout-minutes: 60
    env:
      CARGO_TERM_COLOR: always
    steps:
      - uses: actions/checkout@v5
      - name: Rust with the iOS targets
        run: |
          rustup toolchain install stable --profile minimal
          rustup target add aarch64-apple-ios aarch64-apple-ios-sim x86_64-apple-ios
      - name: HookeFFI.xcframework and Hooke.swift (make ios's first half)
        run: bash ios-app/scripts/build.sh --xcframework-only
      - name: Zip and SwiftPM checksum
        run: |
          mkdir -p dist
          (cd ios-app/HookeKit/Frameworks && ditto -c -k --sequesterRsrc --keepParent HookeFFI.xcframework "$GITHUB_WORKSPACE/dist/HookeFFI.xcframework.zip")
          cp ios-app/HookeKit/Sources/Hooke/Hooke.swift dist/
          checksum=$(cd ios-app/HookeKit && swift package compute-checksum "$GITHUB_WORKSPACE/dist/HookeFFI.xcframework.zip")
          [[ $checksum =~ ^[0-9a-f]{64}$ ]] || { echo "::error::unexpected checksum '$checksum'"; exit 1; }
          echo "$checksum" > dist/HookeFFI.xcframework.zip.checksum
          echo "SwiftPM checksum: $checksum"
      - uses: actions/upload-artifact@v6
        with:
          name: ios-release
          path: dist/*
          if-no-files-found: error

  release:
    needs: [android, ios]
    runs-on: ubuntu-latest
    timeout-minutes: 15
    permissions:
      contents: write
    steps:
      - uses: actions/download-artifact@v7
        with:
          path: dist
          merge-multiple: true
      - name: Release notes with the consumption lines
        run: |
          version=${GITHUB_REF_NAME#v}
          checksum=$(cat dist/HookeFFI.xcframework.zip.checksum)
          url="$GITHUB_SERVER_URL/$GITHUB_REPOSITORY/releases/download/$GITHUB_REF_NAME/HookeFFI.xcframework.zip"
          {
            echo "Android: unzip hooke-maven-$version.zip into hooke-maven/ beside settings.gradle.kts, then"
            echo '```kotlin'
            echo '// settings.gradle.kts, dependencyResolutionManagement { repositories { ... } }'
            echo 'maven { url = uri("hooke-maven") }'
            echo '// the app module'
            echo "implementation(\"dev.hooke:hooke:$version\")"
            echo '```'
            echo "iOS: in Package.swift, with Hooke.swift from this release in Sources/Hooke/"
            echo '```swift'
            echo ".binaryTarget(name: \"HookeFFI\", url: \"$url\", checksum: \"$checksum\"),"
            echo '```'
          } > notes.md
          cat notes.md
          ls -l dist
      - name: The GitHub release (gh, preinstalled on the runner)
        env:
          GH_TOKEN: ${{ github.token }}
        run: |
          gh release create "$GITHUB_REF_NAME" --repo "$GITHUB_REPOSITORY" --title "Hooke $GITHUB_REF_NAME" \
            --notes-file notes.md --verify-tag \
            dist/hooke-maven-*.zip dist/hooke-*.aar dist/HookeFFI.xcframework.zip \
            dist/HookeFFI.xcframework.zip.checksum dist/Hooke.swift
