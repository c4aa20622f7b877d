// :core: every piece of the app that is not UI, in plain Kotlin on the JVM (no Android SDK), so
// that it compiles and is tested on Linux too (scripts/test-jvm.sh does that with kotlinc).
//
// It is written against the generated UniFFI bindings (package dev.hooke). :hooke compiles the
// bindings generated from the Android library into the app; here a separate `bindings` source
// set compiles the host ones (`make bindings`: target/bindings/kotlin, the same files that
// scripts/test-jvm.sh uses) only to compile against (compileOnly) and to run the tests against
// the host library, so the classes exist once in the APK.
plugins {
    alias(libs.plugins.kotlin.jvm)
}

// Java 17 bytecode (the app's level), from whatever JDK 17+ runs Gradle.
java {
    sourceCompatibility = JavaVersion.VERSION_17
    targetCompatibility = JavaVersion.VERSION_17
}
kotlin {
    compilerOptions {
        jvmTarget.set(org.jetbrains.kotlin.gradle.dsl.JvmTarget.JVM_17)
    }
}

val repo = rootProject.layout.projectDirectory.dir("..")
/** `make bindings` writes them from the host library (scripts/build.sh runs it); not committed. */
val bindingsDir = repo.dir("target/bindings/kotlin")
/** The host library for the JVM tests (make bindings builds it). */
val hostLibDir = repo.dir("target/release")

val bindings: SourceSet = sourceSets.create("bindings")
kotlin.sourceSets.named("bindings") { kotlin.srcDir(bindingsDir) }

// The renderer's driver and its offscreen tests (kept apart from the rest; scripts/test-jvm.sh
// compiles them too).
kotlin.sourceSets.named("main") { kotlin.srcDir("src/renderer/kotlin") }
kotlin.sourceSets.named("test") { kotlin.srcDir("src/rendererTest/kotlin") }

sourceSets.named("main") {
    // The paper's Tables 1 and 3: the one JSON file `hooke paper` embeds, as a classpath resource.
    resources.srcDir(repo.dir("rust/hooke-paper"))
    resources.include("hong2016-tables.json")
}

dependencies {
    "bindingsImplementation"(libs.kotlin.stdlib)
    "bindingsCompileOnly"(libs.jna)
    compileOnly(bindings.output)
    compileOnly(libs.jna)

    testImplementation(bindings.output)
    testImplementation(libs.jna)
    testImplementation(libs.junit)
    testImplementation(libs.kotlin.test.junit)
}

val checkBindings by tasks.registering {
    description = "Fails with what to run when the generated bindings are missing."
    val dir = bindingsDir.asFile
    doFirst {
        if (!dir.resolve("dev/hooke").isDirectory) {
            throw GradleException("no generated bindings in $dir: run `make bindings` (or `make android`) first")
        }
    }
}
tasks.named("compileBindingsKotlin") { dependsOn(checkBindings) }

tasks.test {
    // Against the real host library that `make bindings` built with these bindings, as on Linux.
    val lib = hostLibDir.asFile
    systemProperty("jna.library.path", lib.path)
    environment("RUST_BACKTRACE", "0")
    onlyIf("the host library ${lib}/libhooke_ffi.so exists") {
        lib.resolve("libhooke_ffi.so").exists() || lib.resolve("libhooke_ffi.dylib").exists()
    }
}
