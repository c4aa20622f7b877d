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
    # Swift 6 language mode (complete concurrency checking), as HookeKit is built.
    SWIFT_VERSION: "6.0"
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
    # Hosted in the app (TEST_HOST), and linked against the same HookeKit product, which gives
    # it the modules Hooke, HookeCore and HookeFFI (the xcframework's clang module) to import.
    # The product is a dynamic framework that the app embeds, so there is one copy at run time.
    dependencies:
      - target: HookeApp
      - package: HookeKit
        product: HookeKit
        embed: false
    settings:
      base:
        GENERATE_INFOPLIST_FILE: YES
        PRODUCT_BUNDLE_IDENTIFIER: dev.hooke.app.tests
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
