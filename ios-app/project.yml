# XcodeGen description of the iOS app (iPhone and iPad): `xcodegen generate` (run by
# scripts/build.sh) writes HookeApp.xcodeproj, which is not committed.
name: HookeApp
options:
  bundleIdPrefix: dev.hooke
  deploymentTarget:
    iOS: "16.0"
  createIntermediateGroups: true
packages:
  HookeKit:
    path: HookeKit
settings:
  base:
    SWIFT_VERSION: "5.0"
    MARKETING_VERSION: "0.1.0"
    CURRENT_PROJECT_VERSION: "1"
    # Device builds: pass DEVELOPMENT_TEAM=... to xcodebuild (scripts/build.sh forwards it).
    CODE_SIGN_STYLE: Automatic
    # The simulator: ad-hoc signing, no team needed.
    "CODE_SIGN_STYLE[sdk=iphonesimulator*]": Manual
    "CODE_SIGN_IDENTITY[sdk=iphonesimulator*]": "-"
    "DEVELOPMENT_TEAM[sdk=iphonesimulator*]": ""
targets:
  HookeApp:
    type: application
    platform: iOS
    sources: [App/Sources]
    dependencies:
      - package: HookeKit
        product: HookeKit
    settings:
      base:
        PRODUCT_NAME: HookeApp
        PRODUCT_BUNDLE_IDENTIFIER: dev.hooke.app
        TARGETED_DEVICE_FAMILY: "1,2"
        GENERATE_INFOPLIST_FILE: YES
        INFOPLIST_KEY_CFBundleDisplayName: Hooke
        INFOPLIST_KEY_UILaunchScreen_Generation: YES
        INFOPLIST_KEY_UIApplicationSceneManifest_Generation: YES
        INFOPLIST_KEY_UIApplicationSupportsIndirectInputEvents: YES
        INFOPLIST_KEY_UISupportedInterfaceOrientations_iPhone: "UIInterfaceOrientationPortrait UIInterfaceOrientationLandscapeLeft UIInterfaceOrientationLandscapeRight"
        INFOPLIST_KEY_UISupportedInterfaceOrientations_iPad: "UIInterfaceOrientationPortrait UIInterfaceOrientationPortraitUpsideDown UIInterfaceOrientationLandscapeLeft UIInterfaceOrientationLandscapeRight"
        ENABLE_PREVIEWS: YES
  HookeAppTests:
    type: bundle.unit-test
    platform: iOS
    sources: [App/Tests]
    # HookeKit's modules come through the host app (linking the static library into the
    # test bundle too would load two copies of it).
    dependencies:
      - target: HookeApp
    settings:
      base:
        GENERATE_INFOPLIST_FILE: YES
        PRODUCT_BUNDLE_IDENTIFIER: dev.hooke.app.tests
        # Hooke and HookeCore are imported from the modules the app's build put here.
        SWIFT_INCLUDE_PATHS: $(inherited) $(BUILT_PRODUCTS_DIR)
        SWIFT_ENABLE_EXPLICIT_MODULES: NO
  HookeAppUITests:
    type: bundle.ui-testing
    platform: iOS
    sources: [App/UITests]
    dependencies:
      - target: HookeApp
    settings:
      base:
        GENERATE_INFOPLIST_FILE: YES
        PRODUCT_BUNDLE_IDENTIFIER: dev.hooke.app.uitests
schemes:
  HookeApp:
    build:
      targets:
        HookeApp: all
    test:
      gatherCoverageData: false
      targets:
        - HookeAppTests
        - HookeAppUITests
