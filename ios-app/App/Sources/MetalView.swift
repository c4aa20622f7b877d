// The simulation's picture: a UIView backed by a CAMetalLayer that the Rust renderer (wgpu)
// draws into, wrapped for SwiftUI, with the touch gestures: tap or one-finger drag on the
// body pokes it; a drag off the body or with two fingers orbits; pinch zooms; double tap
// resets the camera.
import HookeCore
import QuartzCore
import SwiftUI
import UIKit

/// A view whose layer is a CAMetalLayer; it reports when the layer can be drawn (in a window,
/// with a size), when its pixel size changes, and when it goes away.
final class MetalLayerView: UIView {
    override class var layerClass: AnyClass { CAMetalLayer.self }
    var metalLayer: CAMetalLayer { layer as! CAMetalLayer }

    var onAttach: ((CAMetalLayer, UInt32, UInt32) -> Void)?
    var onResize: ((UInt32, UInt32) -> Void)?
    var onDetach: (() -> Void)?
    private var attachedSize: (UInt32, UInt32)?

    override init(frame: CGRect) {
        super.init(frame: frame)
        // wgpu configures the layer (pixel format, drawable size) when it attaches.
        isMultipleTouchEnabled = true
        accessibilityIdentifier = "simulation.view"
    }

    required init?(coder: NSCoder) { fatalError("not used from a storyboard") }

    /// Points to drawable pixels.
    var scale: CGFloat { traitCollection.displayScale > 0 ? traitCollection.displayScale : 2 }

    override func didMoveToWindow() {
        super.didMoveToWindow()
        if window == nil { detach() } else { attachOrResize() }
    }

    override func layoutSubviews() {
        super.layoutSubviews()
        attachOrResize()
    }

    private func attachOrResize() {
        guard window != nil, bounds.width > 0, bounds.height > 0 else { return }
        metalLayer.contentsScale = scale
        let size = (UInt32((bounds.width * scale).rounded()), UInt32((bounds.height * scale).rounded()))
        metalLayer.drawableSize = CGSize(width: CGFloat(size.0), height: CGFloat(size.1))
        if let old = attachedSize {
            if old != size { onResize?(size.0, size.1) }
        } else {
            onAttach?(metalLayer, size.0, size.1)
        }
        attachedSize = size
    }

    /// Tells the renderer to let go of the layer (leaving the window, or the view going away).
    func detach() {
        guard attachedSize != nil else { return }
        attachedSize = nil
        onDetach?()
    }

    // No detach in deinit: leaving the window (didMoveToWindow) and dismantleUIView detach, and
    // the step loop retains the layer until the renderer has let go of its pointer to it.
}

struct MetalView: UIViewRepresentable {
    @ObservedObject var model: SimulationModel

    func makeCoordinator() -> Coordinator { Coordinator(model: model) }

    func makeUIView(context: Context) -> MetalLayerView {
        let view = MetalLayerView(frame: .zero)
        let model = self.model
        view.onAttach = { layer, w, h in model.layerAttached(layer, width: w, height: h) }
        view.onResize = { w, h in model.layerResized(width: w, height: h) }
        view.onDetach = { model.layerDetached() }
        context.coordinator.install(on: view)
        return view
    }

    func updateUIView(_ view: MetalLayerView, context: Context) {}

    static func dismantleUIView(_ view: MetalLayerView, coordinator: Coordinator) {
        view.detach()
    }

    @MainActor
    final class Coordinator: NSObject, UIGestureRecognizerDelegate {
        let model: SimulationModel
        private weak var view: MetalLayerView?
        private var lastTranslation = CGPoint.zero
        private var lastPinch: CGFloat = 1

        init(model: SimulationModel) { self.model = model }

        func install(on view: MetalLayerView) {
            self.view = view
            let tap = UITapGestureRecognizer(target: self, action: #selector(tap(_:)))
            let doubleTap = UITapGestureRecognizer(target: self, action: #selector(doubleTap(_:)))
            doubleTap.numberOfTapsRequired = 2
            tap.require(toFail: doubleTap)
            let drag = UIPanGestureRecognizer(target: self, action: #selector(drag(_:)))
            drag.maximumNumberOfTouches = 1
            let twoFingers = UIPanGestureRecognizer(target: self, action: #selector(twoFingerDrag(_:)))
            twoFingers.minimumNumberOfTouches = 2
            let pinch = UIPinchGestureRecognizer(target: self, action: #selector(pinch(_:)))
            for g in [tap, doubleTap, drag, twoFingers, pinch] as [UIGestureRecognizer] {
                g.delegate = self
                view.addGestureRecognizer(g)
            }
        }

        /// Gesture location in drawable pixels (the renderer's pick coordinates).
        private func pixels(_ g: UIGestureRecognizer) -> (Double, Double) {
            guard let view else { return (0, 0) }
            let p = g.location(in: view)
            return (Double(p.x * view.scale), Double(p.y * view.scale))
        }

        @objc func tap(_ g: UITapGestureRecognizer) {
            let (x, y) = pixels(g)
            model.tap(x: x, y: y)
        }

        @objc func doubleTap(_ g: UITapGestureRecognizer) { model.resetCamera() }

        @objc func drag(_ g: UIPanGestureRecognizer) {
            let (x, y) = pixels(g)
            switch g.state {
            case .began:
                lastTranslation = .zero
                model.dragBegan(x: x, y: y)
            case .changed:
                // Poke or orbit: the loop thread decided when the drag began (it picks there).
                let (dx, dy) = translationDelta(g)
                model.dragMoved(x: x, y: y, dx: dx, dy: dy)
            default:
                model.dragEnded()
            }
        }

        @objc func twoFingerDrag(_ g: UIPanGestureRecognizer) {
            switch g.state {
            case .began: lastTranslation = .zero
            case .changed: orbit(by: g)
            default: break
            }
        }

        private func orbit(by g: UIPanGestureRecognizer) {
            let (dx, dy) = translationDelta(g)
            model.orbit(dx: dx, dy: dy)
        }

        /// Points moved since the last update of this drag.
        private func translationDelta(_ g: UIPanGestureRecognizer) -> (Double, Double) {
            let t = g.translation(in: view)
            defer { lastTranslation = t }
            return (Double(t.x - lastTranslation.x), Double(t.y - lastTranslation.y))
        }

        @objc func pinch(_ g: UIPinchGestureRecognizer) {
            switch g.state {
            case .began: lastPinch = 1
            case .changed:
                model.pinch(previous: Double(lastPinch), current: Double(g.scale))
                lastPinch = g.scale
            default: break
            }
        }

        func gestureRecognizer(_ g: UIGestureRecognizer,
                               shouldRecognizeSimultaneouslyWith other: UIGestureRecognizer) -> Bool {
            // Pinch and two-finger orbit together; nothing else overlaps.
            (g is UIPinchGestureRecognizer && other is UIPanGestureRecognizer)
                || (g is UIPanGestureRecognizer && other is UIPinchGestureRecognizer)
        }
    }
}
