// :hooke: the native Hooke library for the app. It holds
// - the generated Kotlin bindings (package dev.hooke), written by scripts/build.sh into
//   src/generated/uniffi from the arm64 library it builds (never committed);
// - the libraries themselves in src/main/jniLibs/{arm64-v8a,armeabi-v7a,x86_64} (cargo-ndk,
//   16 KB pages; scripts/build.sh);
// - JNA as an @aar (it carries libjnidispatch.so for each ABI);
// - HookeSurface, the JNI entry point that turns a Surface into an ANativeWindow for the renderer.
// It re-exports :core, the plain-Kotlin logic written against the same bindings.
plugins {
    alias(libs.plugins.android.library)
}

android {
    namespace = "dev.hooke"
    compileSdk = 36

    defaultConfig {
        minSdk = 26
        consumerProguardFiles("consumer-rules.pro")
        ndk {
            abiFilters += listOf("arm64-v8a", "armeabi-v7a", "x86_64")
        }
    }

    compileOptions {
        sourceCompatibility = JavaVersion.VERSION_17
        targetCompatibility = JavaVersion.VERSION_17
    }

    sourceSets.getByName("main") {
        kotlin.srcDir("src/generated/uniffi")
    }
}

dependencies {
    api(project(":core"))
    api("net.java.dev.jna:jna:${libs.versions.jna.get()}@aar")
}

val checkNatives by tasks.registering {
    description = "Fails with what to run when the libraries or the bindings are missing."
    val root = layout.projectDirectory.asFile
    doFirst {
        val missing = listOf("arm64-v8a", "armeabi-v7a", "x86_64")
            .map { root.resolve("src/main/jniLibs/$it/libhooke_ffi.so") }
            .filterNot { it.exists() } +
            listOf(root.resolve("src/generated/uniffi/dev/hooke")).filterNot { it.isDirectory }
        if (missing.isNotEmpty()) {
            throw GradleException("missing ${missing.joinToString()}: run `make android` (or android-app/scripts/build.sh) first")
        }
    }
}
tasks.named("preBuild") { dependsOn(checkNatives) }
