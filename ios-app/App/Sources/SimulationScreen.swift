// The simulation screen: the Metal view, the pickers (model, resolution, integrator,
// backend; unavailable backends disabled with the reason), start/pause/reset, the timing
// overlay with its history plot, and the blow-up banner with the suggested dt.
import Hooke
import HookeCore
import SwiftUI

struct SimulationScreen: View {
    @EnvironmentObject var model: SimulationModel

    var body: some View {
        let state = model.state
        ZStack(alignment: .topLeading) {
            MetalView(model: model)
                .ignoresSafeArea(edges: [.top, .horizontal])
            VStack(alignment: .leading, spacing: 8) {
                TimingOverlay(statistics: model.snapshot.statistics, state: state, lastReport: model.snapshot.lastReport)
                if let problem = model.rendererProblem {
                    Banner(text: problem, systemImage: "display.trianglebadge.exclamationmark")
                        .accessibilityIdentifier("banner.renderer")
                }
                Spacer()
                if let error = state.error { ErrorBanner(error: error) }
                if let notice = state.notice {
                    Banner(text: notice, systemImage: "info.circle").accessibilityIdentifier("banner.notice")
                }
                if !model.isReady {
                    ProgressView("Building the scene…").accessibilityIdentifier("progress.building")
                }
                // Until the first scene exists there is nothing to pick or start.
                Controls(state: state).disabled(!model.isReady)
            }
            .padding()
        }
    }
}

/// A short message on a translucent card.
struct Banner: View {
    var text: String
    var systemImage: String
    var body: some View {
        Label(text, systemImage: systemImage)
            .font(.footnote)
            .padding(8)
            .background(.thinMaterial, in: RoundedRectangle(cornerRadius: 8))
    }
}

/// What stopped the simulation; for a blow-up, the suggested dt and a button to apply it.
struct ErrorBanner: View {
    @EnvironmentObject var model: SimulationModel
    var error: ScreenError

    var body: some View {
        VStack(alignment: .leading, spacing: 6) {
            Label(error.description, systemImage: "exclamationmark.triangle.fill")
                .font(.footnote)
                .foregroundStyle(.red)
                .accessibilityIdentifier("banner.error")
            HStack {
                if let dt = error.suggestedDt {
                    Button("Apply dt = \(Format.seconds(dt))") { model.applySuggestedDt() }
                        .buttonStyle(.borderedProminent)
                        .accessibilityIdentifier("button.applyDt")
                }
                Button("Reset") { model.reset() }.buttonStyle(.bordered)
            }
        }
        .padding(8)
        .background(.thinMaterial, in: RoundedRectangle(cornerRadius: 8))
    }
}

/// Pickers and the start/pause/reset buttons.
struct Controls: View {
    @EnvironmentObject var model: SimulationModel
    var state: ScreenState

    var body: some View {
        let s = state.selection
        VStack(alignment: .leading, spacing: 8) {
            HStack {
                Picker("Model", selection: Binding(get: { s.model }, set: { model.select(s.with(model: $0)) })) {
                    ForEach(ModelKind.all, id: \.self) { Text($0.name).tag($0) }
                }
                .accessibilityIdentifier("picker.model")
                Picker("Resolution", selection: Binding(get: { s.resolution }, set: {
                    var n = s
                    n.resolution = $0
                    model.select(n)
                })) {
                    ForEach(s.model.resolutions, id: \.self) { Text($0).tag($0) }
                }
                .accessibilityIdentifier("picker.resolution")
                Picker("Integrator", selection: Binding(get: { s.integrator }, set: {
                    var n = s
                    n.integrator = $0
                    model.select(n)
                })) {
                    ForEach(Integrator.all, id: \.self) { Text($0.label).tag($0) }
                }
                .accessibilityIdentifier("picker.integrator")
                BackendMenu(state: state)
                Picker("Goal", selection: Binding(get: { s.goal }, set: {
                    var n = s
                    n.goal = $0
                    model.select(n)
                })) {
                    ForEach(MethodGoal.all, id: \.self) { Text($0.label).tag($0) }
                }
                .accessibilityIdentifier("picker.goal")
            }
            .pickerStyle(.menu)
            if s.integrator == .projective { ProjectivePickers(selection: s) }
            HStack {
                Button {
                    model.start()
                } label: {
                    Label(state.phase == .paused ? "Resume" : "Start", systemImage: "play.fill")
                }
                .disabled(!state.canStart)
                .accessibilityIdentifier("button.start")
                Button { model.pause() } label: { Label("Pause", systemImage: "pause.fill") }
                    .disabled(!state.canPause)
                    .accessibilityIdentifier("button.pause")
                Button { model.reset() } label: { Label("Reset", systemImage: "arrow.counterclockwise") }
                    .accessibilityIdentifier("button.reset")
                Button("Reset view") { model.resetCamera() }
                    .accessibilityIdentifier("button.resetCamera")
                Spacer()
                DtLabel(state: state)
            }
            .buttonStyle(.bordered)
            ForEach(state.backends.filter { !$0.isAvailable }) { o in
                Text("\(o.backend.name): unavailable, \(o.unavailableReason ?? "")")
                    .font(.caption2)
                    .foregroundStyle(.secondary)
                    .lineLimit(2)
            }
        }
        .padding(10)
        .background(.regularMaterial, in: RoundedRectangle(cornerRadius: 12))
    }
}

/// Projective dynamics' scheme and iterations per step ("default": the library's).
struct ProjectivePickers: View {
    @EnvironmentObject var model: SimulationModel
    var selection: Selection

    var body: some View {
        HStack {
            Picker("Scheme", selection: Binding(get: { selection.scheme }, set: {
                var n = selection
                n.scheme = $0
                model.select(n)
            })) {
                Text("default").tag(Scheme?.none)
                ForEach(Scheme.all, id: \.self) { Text($0.name).tag(Scheme?.some($0)) }
            }
            .accessibilityIdentifier("picker.scheme")
            Picker("Iterations", selection: Binding(get: { selection.iterations }, set: {
                var n = selection
                n.iterations = $0
                model.select(n)
            })) {
                Text("default").tag(UInt32?.none)
                ForEach(projectiveIterationChoices, id: \.self) { Text("\($0)").tag(UInt32?.some($0)) }
            }
            .accessibilityIdentifier("picker.iterations")
        }
        .pickerStyle(.menu)
    }
}

/// The backend menu: every backend, the unavailable ones disabled with the library's reason.
struct BackendMenu: View {
    @EnvironmentObject var model: SimulationModel
    var state: ScreenState

    var body: some View {
        Menu {
            ForEach(state.backends) { o in
                Button {
                    var n = state.selection
                    n.backend = o.backend
                    model.select(n)
                } label: {
                    if o.backend == state.selection.backend {
                        Label(o.backend.name, systemImage: "checkmark")
                    } else {
                        Text(o.backend.name)
                    }
                    if let why = o.unavailableReason { Text(why) }
                }
                .disabled(!o.isAvailable)
                .accessibilityIdentifier("backend.\(o.backend.name)")
            }
        } label: {
            Label(state.selection.backend.name, systemImage: "cpu")
        }
        .accessibilityIdentifier("picker.backend")
    }
}

struct DtLabel: View {
    @EnvironmentObject var model: SimulationModel
    var state: ScreenState

    var body: some View {
        HStack(spacing: 6) {
            Text("dt \(state.dt.map(Format.seconds) ?? "–")\(state.dtIsAuto ? " (auto)" : "")")
                .font(.caption.monospacedDigit())
                .accessibilityIdentifier("label.dt")
            if !state.dtIsAuto {
                Button("Auto") { model.useAutoDt() }.font(.caption)
            }
        }
    }
}

/// Force / integrate / total ms per step, steps/s and FPS over the last frames, and the
/// history of total ms per step.
struct TimingOverlay: View {
    var statistics: TimingStatistics
    var state: ScreenState
    var lastReport: StepReport?

    var body: some View {
        VStack(alignment: .leading, spacing: 2) {
            Text("\(state.selection.model.name) \(state.selection.resolution): \(state.nodes) nodes, \(state.springs) springs")
                .font(.caption.bold())
            row("force", statistics.forceMs, unit: "ms/step")
            row("integrate", statistics.integrateMs, unit: "ms/step")
            row("total", statistics.totalMs, unit: "ms/step")
                .accessibilityIdentifier("overlay.total")
            HStack {
                Text("steps/s \(Format.rate(statistics.snapshot?.stepsPerSecond))")
                    .accessibilityIdentifier("overlay.stepsPerSecond")
                Text("FPS \(Format.fps(statistics.fps))")
                    .accessibilityIdentifier("overlay.fps")
                if let r = statistics.renderMs { Text("draw \(Format.ms(r.mean)) ms") }
            }
            Text(Format.realtime(statistics.realtimeFactor))
                .accessibilityIdentifier("overlay.realtime")
            if let m = state.method {
                Text(Format.published(m, goal: state.selection.goal))
                    .accessibilityIdentifier("overlay.method")
            }
            if let report = lastReport {
                Text(Format.work(report)).accessibilityIdentifier("overlay.work")
            }
            HistoryPlotView(values: statistics.history, capacity: statistics.window)
                .frame(width: 180, height: 44)
        }
        .font(.caption.monospacedDigit())
        .padding(8)
        .background(.thinMaterial, in: RoundedRectangle(cornerRadius: 8))
    }

    /// "total  0.0312 ms/step  (0.0290–0.0410, p95 0.0400)".
    private func row(_ name: String, _ s: WindowSummary?, unit: String) -> some View {
        let value = s.map { "\(Format.ms($0.mean)) \(unit)  (\(Format.ms($0.min))–\(Format.ms($0.max)), p95 \(Format.ms($0.p95)))" }
        return Text("\(name.padding(toLength: 9, withPad: " ", startingAt: 0)) \(value ?? "–")")
            .accessibilityLabel("\(name) \(value ?? "none")")
    }
}

/// The total ms per step of the last frames as a line, with its 1-2-5 ceiling.
struct HistoryPlotView: View {
    var values: [Double]
    var capacity: Int

    var body: some View {
        Canvas { context, size in
            let plot = HistoryPlot(values: values, capacity: capacity, width: size.width, height: size.height)
            var frame = Path()
            frame.addRect(CGRect(origin: .zero, size: size))
            context.stroke(frame, with: .color(.secondary.opacity(0.4)), lineWidth: 0.5)
            guard let first = plot.points.first else { return }
            var line = Path()
            line.move(to: CGPoint(x: first.x, y: first.y))
            for p in plot.points.dropFirst() { line.addLine(to: CGPoint(x: p.x, y: p.y)) }
            context.stroke(line, with: .color(.accentColor), lineWidth: 1.5)
            context.draw(Text("\(Format.ms(plot.ceiling)) ms").font(.system(size: 8)), at: CGPoint(x: 2, y: 2), anchor: .topLeading)
        }
        .accessibilityIdentifier("overlay.plot")
    }
}
