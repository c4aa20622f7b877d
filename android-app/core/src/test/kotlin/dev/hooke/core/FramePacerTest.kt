package dev.hooke.core

import org.junit.Assert.assertEquals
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
}
