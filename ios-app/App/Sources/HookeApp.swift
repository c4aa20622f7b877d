// The app: two screens (simulation, benchmark) on one shared simulation model. Everything
// that is not UI lives in HookeCore (tested on Linux); this layer only draws and forwards.
import Hooke
import HookeCore
import SwiftUI

@main
struct HookeApp: App {
    @Environment(\.scenePhase) private var scenePhase
    @StateObject private var simulation = SimulationModel(selection: SimulationModel.launchSelection())
    @StateObject private var benchmark = BenchmarkModel()

    var body: some Scene {
        WindowGroup {
            ContentView()
                .environmentObject(simulation)
                .environmentObject(benchmark)
        }
        .onChange(of: scenePhase) { phase in
            // Pause when not visible (inactive or background); resume what that paused.
            simulation.visibilityChanged(visible: phase == .active)
        }
    }
}

struct ContentView: View {
    var body: some View {
        TabView {
            SimulationScreen()
                .tabItem { Label("Simulation", systemImage: "cube.transparent") }
            BenchmarkScreen()
                .tabItem { Label("Benchmark", systemImage: "speedometer") }
        }
    }
}
