// The JUnit entry point of android-app/scripts/test-jvm.sh: runs the named test classes and
// ends with one "android-core: N passed, N failed" line.
package dev.hooke.core

import kotlin.system.exitProcess
import org.junit.internal.TextListener
import org.junit.runner.JUnitCore

fun main(args: Array<String>) {
    val junit = JUnitCore()
    junit.addListener(TextListener(System.out))
    val result = junit.run(*args.map { Class.forName(it) }.toTypedArray())
    val passed = result.runCount - result.failureCount - result.assumptionFailureCount
    val skipped = result.ignoreCount + result.assumptionFailureCount
    println("android-core: $passed passed, ${result.failureCount} failed" + if (skipped > 0) ", $skipped skipped" else "")
    exitProcess(if (result.wasSuccessful()) 0 else 1)
}
