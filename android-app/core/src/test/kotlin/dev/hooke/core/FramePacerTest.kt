package dev.hooke.core

import org.junit.Assert.assertEquals
import org.junit.Assert.assertTrue
import org.junit.Test

class FramePacerTest {
    @Test fun framesFillTheBudgetUpToRealTime() {
        val p = FramePacer(budgetMs = 12.0, maxFrames = 10)
        assertEquals(1, p.frames)
        p.record(stepMs = 2.0, framesStepped = 1) // 2 ms a sub-frame: 6 fit in 12 ms
        assertEquals(6, p.frames)
        p.record(18.0, 6) // 3 ms a sub-frame: 4
        assertEquals(4, p.frames)
        p.record(0.5, 4) // light: capped at real time
        assertEquals(10, p.frames)
        p.record(100.0, 10) // heavy: one sub-frame a display frame
        assertEquals(1, p.frames)
        p.record(0.0, 3) // no step taken (dt longer than the sub-frames)
        assertEquals(10, p.frames)
        p.record(Double.NaN, 3)
        p.record(5.0, 0)
        assertEquals(10, p.frames)
        p.reset()
        assertEquals(1, p.frames)
        assertEquals(1.0 / 600, FramePacer.SUB_FRAME, 0.0)
    }

    /** Display frames at [hz] from [start] ns: each one's vsync time. */
    private fun vsyncs(hz: Int, count: Int, start: Long = 0L): List<Long> =
        (0 until count).map { start + it * 1_000_000_000L / hz }

    @Test fun displayFramesStepRealTimeAtAnyRefreshRate() {
        for ((hz, perFrame) in listOf(60 to 10, 120 to 5)) {
            val p = FramePacer()
            p.record(0.1, 1) // a light scene: the budget allows every sub-frame
            val times = vsyncs(hz, 30)
            p.vsync(times[0]) // the first frame has no interval yet
            for (t in times.drop(1)) {
                p.vsync(t)
                assertEquals("$hz Hz", perFrame, p.frames)
            }
        }
        // 90 Hz: 6.67 sub-frames a frame, so 6s and 7s that add up to real time.
        val p = FramePacer()
        p.record(0.1, 1)
        var stepped = 0
        val times = vsyncs(90, 91)
        p.vsync(times[0])
        for (t in times.drop(1)) {
            p.vsync(t)
            assertTrue("${p.frames}", p.frames in 6..7)
            stepped += p.frames
        }
        assertEquals(600, stepped) // one simulated second in one second of 90 Hz frames
    }

    @Test fun theBudgetStillCapsAndGapsAreNotCaughtUp() {
        val p = FramePacer(budgetMs = 12.0, maxFrames = 10)
        p.vsync(0L)
        p.vsync(8_333_333L) // 120 Hz: 5 sub-frames of display time
        assertEquals(1, p.frames) // a new scene: one until a step is timed
        p.record(stepMs = 9.0, framesStepped = 3) // 3 ms a sub-frame: 4 fit the budget
        assertEquals(4, p.frames)
        p.record(0.1, 1)
        assertEquals(5, p.frames) // the display, not the budget, limits now
        // Back after 5 s in the background (or frames dropped): one frame's worth, not 3000.
        p.vsync(5_008_333_333L)
        assertEquals(10, p.frames)
        p.vsync(5_016_666_667L)
        assertEquals(5, p.frames) // 8.33 ms again, nothing carried over from the gap
        // A clock that does not move on (a repeated frame time) changes nothing.
        p.vsync(5_016_666_667L)
        assertEquals(5, p.frames)
        // reset() is a new scene: the budget starts over, the display's clock does not.
        p.reset()
        assertEquals(1, p.frames)
        p.record(0.1, 1)
        p.vsync(5_025_000_000L)
        assertEquals(5, p.frames)
    }
}
