package dev.hooke.app

import androidx.compose.ui.semantics.SemanticsProperties
import androidx.compose.ui.semantics.getOrNull
import androidx.compose.ui.test.assertTextContains
import androidx.compose.ui.test.junit4.createAndroidComposeRule
import androidx.compose.ui.test.onAllNodesWithTag
import androidx.compose.ui.test.onNodeWithTag
import androidx.compose.ui.test.performClick
import androidx.test.ext.junit.runners.AndroidJUnit4
import org.junit.Assert.assertTrue
import org.junit.Rule
import org.junit.Test
import org.junit.runner.RunWith

/**
 * On an emulator or a phone: opens the app, runs the 50x50 cloth on the threads backend and
 * waits for the timing overlay to show real numbers; then reruns one cell row of Table 1.
 */
@RunWith(AndroidJUnit4::class)
class ClothTimingsTest {
    @get:Rule
    val compose = createAndroidComposeRule<MainActivity>()

    private fun textOf(tag: String): String =
        compose.onNodeWithTag(tag, useUnmergedTree = true).fetchSemanticsNode()
            .config.getOrNull(SemanticsProperties.Text)?.joinToString(" ") { it.text }.orEmpty()

    private fun waitForTag(tag: String, timeoutMs: Long = 30_000) =
        compose.waitUntil(timeoutMs) { compose.onAllNodesWithTag(tag, useUnmergedTree = true).fetchSemanticsNodes().isNotEmpty() }

    @Test
    fun cloth50x50OnThreadsShowsTimings() {
        waitForTag("scene-info") // the library is loaded and the default scene built
        compose.onNodeWithTag("picker-model").performClick()
        compose.onNodeWithTag("picker-model-cloth").performClick()
        compose.onNodeWithTag("picker-resolution").performClick()
        compose.onNodeWithTag("picker-resolution-50x50").performClick()
        compose.onNodeWithTag("picker-backend").performClick()
        compose.onNodeWithTag("picker-backend-threads").performClick()
        compose.waitUntil(10_000) { textOf("scene-info").startsWith("2,500 nodes · 14,502 springs") }
        compose.onNodeWithTag("picker-backend").assertTextContains("threads", substring = true)

        compose.onNodeWithTag("start").performClick()
        waitForTag("timing-total")
        val total = Regex("""^total ([0-9.]+) ms/step""").find(textOf("timing-total"))
        assertTrue(textOf("timing-total"), total != null && total.groupValues[1].toDouble() > 0.0)
        assertTrue(textOf("timing-force"), Regex("""^force [0-9.]+ ms$""").matches(textOf("timing-force")))
        assertTrue(textOf("timing-integrate"), Regex("""^integrate [0-9.]+ ms$""").matches(textOf("timing-integrate")))
        // Steps per second and a frame rate once a few frames have gone by.
        compose.waitUntil(15_000) {
            val m = Regex("""^([0-9., ]+) steps/s · ([0-9., ]+) FPS$""").find(textOf("timing-rate"))
            m != null && m.groupValues[1].filter { it != ',' && it != ' ' }.toDouble() > 0 &&
                m.groupValues[2].filter { it != ',' && it != ' ' }.toDouble() > 1
        }
        compose.onNodeWithTag("pause").performClick()
        compose.onNodeWithTag("start").assertTextContains("Resume")
    }

    @Test
    fun table1RowRunsBesideThePapersNumbers() {
        compose.onNodeWithTag("tab-benchmark").performClick()
        waitForTag("size-50x50")
        for (size in listOf("70x70", "100x100", "200x200", "500x400", "700x500")) compose.onNodeWithTag("size-$size").performClick()
        compose.onNodeWithTag("bench-run").performClick()
        waitForTag("bench-table-1", timeoutMs = 120_000)
        val table = textOf("bench-table-1")
        assertTrue(table, table.contains("paper cpu") && table.contains("paper threads") && table.contains("paper gpu"))
        assertTrue(table, Regex("""50x50 +2500 \(2500\) +14502 / 29004 \(29004\) +euler """).containsMatchIn(table))
        assertTrue(table, table.contains("19.48") && table.contains("6.60"))
    }
}
