package dev.hooke.app

import android.app.Application
import android.os.Build
import androidx.lifecycle.AndroidViewModel
import androidx.lifecycle.viewModelScope
import dev.hooke.Backend
import dev.hooke.HookeException
import dev.hooke.core.BackendOption
import dev.hooke.core.Backends
import dev.hooke.core.BenchmarkFormat
import dev.hooke.core.BenchmarkPlan
import dev.hooke.core.BenchmarkProgress
import dev.hooke.core.BenchmarkResult
import dev.hooke.core.BenchmarkRunner
import dev.hooke.core.Catalog
import dev.hooke.core.PaperData
import dev.hooke.core.PaperTableId
import dev.hooke.core.ScreenError
import kotlinx.coroutines.Dispatchers
import kotlinx.coroutines.Job
import kotlinx.coroutines.flow.MutableStateFlow
import kotlinx.coroutines.flow.StateFlow
import kotlinx.coroutines.flow.asStateFlow
import kotlinx.coroutines.flow.update
import kotlinx.coroutines.isActive
import kotlinx.coroutines.launch

/** What the benchmark screen shows. */
data class BenchmarkUiState(
    val table: PaperTableId = PaperTableId.TABLE1,
    /** The paper's sizes by table, and which of them are ticked. */
    val sizes: Map<PaperTableId, List<String>> = emptyMap(),
    val picked: Map<PaperTableId, Set<String>> = emptyMap(),
    /** Our backends that are ticked (the table's own columns by default). */
    val backends: Set<Backend> = setOf(Backend.SERIAL, Backend.THREADS, Backend.GPU, Backend.GPU_HYBRID),
    val options: List<BackendOption> = emptyList(),
    val running: Boolean = false,
    val progress: BenchmarkProgress? = null,
    val results: Map<PaperTableId, BenchmarkResult> = emptyMap(),
    val error: String? = null,
    val device: String = "",
)

/** Reruns the paper's tables on this phone, off the UI thread, and shares them as text. */
class BenchmarkViewModel(app: Application) : AndroidViewModel(app) {
    private val _state = MutableStateFlow(BenchmarkUiState(device = deviceLabel()))
    val state: StateFlow<BenchmarkUiState> = _state.asStateFlow()

    private val _paper = MutableStateFlow<PaperData?>(null)

    /** The paper's tables, once loaded off the UI thread (null until then: nothing to run). */
    val paper: StateFlow<PaperData?> = _paper.asStateFlow()

    private var job: Job? = null

    @Volatile private var cancelled = false

    init {
        viewModelScope.launch(Dispatchers.Default) {
            val data = PaperData.load()
            _paper.value = data
            val sizes = PaperTableId.entries.associateWith { data.table(it).sizes }
            val options = Backends.probe()
            _state.update { it.copy(sizes = sizes, picked = sizes.mapValues { (_, v) -> v.toSet() }, options = options) }
        }
    }

    fun pickTable(table: PaperTableId) = _state.update { it.copy(table = table) }

    fun toggleSize(size: String) = _state.update {
        val now = it.picked[it.table].orEmpty()
        it.copy(picked = it.picked + (it.table to if (size in now) now - size else now + size))
    }

    fun toggleBackend(backend: Backend) = _state.update {
        it.copy(backends = if (backend in it.backends) it.backends - backend else it.backends + backend)
    }

    /** The backends offered for [table]: its own three columns and the paper's mutex method. */
    fun offered(table: PaperTableId): List<Backend> = table.backends + Backend.PAPER_MUTEX

    fun runBenchmark() {
        val s = _state.value
        val data = _paper.value ?: return
        if (s.running) return
        val sizes = data.table(s.table).sizes.filter { it in s.picked[s.table].orEmpty() }
        val backends = Catalog.backends.filter { it in s.backends && it in offered(s.table) }
        if (sizes.isEmpty() || backends.isEmpty()) {
            _state.update { it.copy(error = "Pick at least one size and one backend.") }
            return
        }
        val plan = BenchmarkPlan(s.table, sizes = sizes, backends = backends)
        cancelled = false
        _state.update { it.copy(running = true, error = null, progress = BenchmarkProgress(0, sizes.size * 3 * backends.size, "starting")) }
        job = viewModelScope.launch(Dispatchers.Default) {
            try {
                val result = BenchmarkRunner(data).run(
                    plan,
                    backends = s.options,
                    device = s.device,
                    progress = { p -> _state.update { it.copy(progress = p) } },
                    cancelled = { cancelled || !isActive },
                )
                _state.update { it.copy(results = it.results + (plan.table to result)) }
            } catch (e: HookeException) {
                _state.update { it.copy(error = ScreenError.of(e).message) }
            } finally {
                _state.update { it.copy(running = false) }
            }
        }
    }

    fun cancel() {
        cancelled = true
    }

    /** Every table run so far, as markdown, with the paper's citation. */
    fun shareText(): String =
        BenchmarkFormat.share(PaperTableId.entries.mapNotNull { _state.value.results[it] }, _paper.value?.source.orEmpty())

    companion object {
        fun deviceLabel(): String =
            "${Build.MANUFACTURER} ${Build.MODEL} (${Build.SUPPORTED_ABIS.firstOrNull() ?: "?"}, " +
                "${Runtime.getRuntime().availableProcessors()} cores, Android ${Build.VERSION.RELEASE})"
    }
}
