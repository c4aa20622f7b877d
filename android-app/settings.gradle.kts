// Hooke for Android: :hooke (the native library, its generated bindings, JNA and the JNI
// surface entry point), :core (every piece of logic that is not UI, plain Kotlin/JVM) and :app
// (the Compose screens). scripts/build.sh (make android) builds the natives and bindings first.
pluginManagement {
    repositories {
        google()
        mavenCentral()
        gradlePluginPortal()
    }
}

dependencyResolutionManagement {
    repositoriesMode.set(RepositoriesMode.FAIL_ON_PROJECT_REPOS)
    repositories {
        google()
        mavenCentral()
    }
}

rootProject.name = "hooke-android"
include(":hooke", ":core", ":app")
