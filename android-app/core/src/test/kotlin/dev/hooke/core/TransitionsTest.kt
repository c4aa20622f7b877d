package dev.hooke.core

import dev.hooke.core.Action.*
import dev.hooke.core.Phase.*
import org.junit.Assert.assertEquals
import org.junit.Test

class TransitionsTest {
    private val unstable = ScreenError.Unstable(step = 12, time = 0.2, suggestedDt = 1e-4)
    private val gpu = ScreenError.GpuUnavailable("no adapter")

    @Test fun startPauseReset() {
        assertEquals(RUNNING, Transitions.next(IDLE, START))
        assertEquals(null, Transitions.next(IDLE, PAUSE))
        assertEquals(PAUSED, Transitions.next(RUNNING, PAUSE))
        assertEquals(null, Transitions.next(RUNNING, START))
        assertEquals(RUNNING, Transitions.next(PAUSED, START))
        assertEquals(null, Transitions.next(PAUSED, PAUSE))
        for (p in Phase.entries) {
            assertEquals(IDLE, Transitions.next(p, RESET))
            assertEquals(IDLE, Transitions.next(p, REBUILD))
            assertEquals(FAILED, Transitions.next(p, FAIL))
        }
    }

    @Test fun failuresOfferWhatFitsThem() {
        assertEquals(null, Transitions.next(FAILED, START, unstable))
        assertEquals(null, Transitions.next(FAILED, PAUSE, unstable))
        assertEquals(RUNNING, Transitions.next(FAILED, APPLY_SUGGESTED_DT, unstable))
        assertEquals(null, Transitions.next(FAILED, APPLY_SUGGESTED_DT, gpu))
        assertEquals(null, Transitions.next(RUNNING, APPLY_SUGGESTED_DT, unstable))
        // Dismiss: a blown-up state starts over; a refused swap leaves the run paused.
        assertEquals(IDLE, Transitions.next(FAILED, DISMISS, unstable, before = RUNNING))
        assertEquals(PAUSED, Transitions.next(FAILED, DISMISS, gpu, before = RUNNING))
        assertEquals(PAUSED, Transitions.next(FAILED, DISMISS, gpu, before = PAUSED))
        assertEquals(IDLE, Transitions.next(FAILED, DISMISS, gpu, before = IDLE))
        assertEquals(null, Transitions.next(RUNNING, DISMISS))
    }

    @Test fun theStateSaysWhatIsOffered() {
        val s = ScreenState(phase = FAILED, error = unstable, before = RUNNING)
        assertEquals(listOf(RESET, FAIL, APPLY_SUGGESTED_DT, DISMISS, REBUILD), Action.entries.filter { s.can(it) })
        assertEquals(listOf(PAUSE, RESET, FAIL, REBUILD), Action.entries.filter { ScreenState(phase = RUNNING).can(it) })
        assertEquals("Unstable at step 12 (t = 0.2000 s); try dt = 1.000e-04 s", unstable.message)
    }
}
