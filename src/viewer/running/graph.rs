//! The multipass shader's turn in a frame ([`super::super::multipass::GraphView`]):
//! its trace, its keys, its reloads and its clock. The part of [`Running`] that runs a
//! graph instead of the renderer.

use anyhow::Result;
use winit::event::{ElementState, KeyEvent};
use winit::keyboard::{KeyCode, PhysicalKey};

use raysandbox::pipeline::DISPLAY_ENCODED_FORMAT;
use raysandbox::renderer::FrameParams;

use super::super::js_keys::js_key_code;
use super::Running;

impl Running {
    /// Draws the graph's next frame into the trace target when the image is stale;
    /// returns the size drawn. A new size clears the buffers and restarts `iFrame`.
    pub(super) fn trace_graph_if_stale(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
    ) -> Result<Option<[u32; 2]>> {
        let size = self.view.trace_size(self.gpu.device.limits().max_texture_dimension_2d);
        let Some(graph) = self.graph.as_mut() else { return Ok(None) };
        let Some(runner) = graph.runner.as_mut() else { return Ok(None) };
        let bottom_up = runner.rows_bottom_up();
        if self.compositor.ensure_targets_as(
            &self.gpu.device,
            &self.renderer,
            size,
            DISPLAY_ENCODED_FORMAT,
            bottom_up,
        ) {
            self.traced = None;
        }
        if runner.size() != size {
            // Shadertoy starts again at a new size: black buffers, frame 0.
            self.clock.frame = 0;
        }
        let key = self.image_key();
        if self.traced.as_ref() == Some(&key) {
            return Ok(None);
        }
        let mut frame = FrameParams::new(&self.view.camera, size)?;
        (frame.time, frame.mouse, frame.mouse_buttons) = self.shader_inputs(size);
        frame.frame_index = self.clock.frame;
        self.site.fill(&mut frame, self.clock.seconds());
        let Some(graph) = self.graph.as_mut() else { return Ok(None) };
        let Some(runner) = graph.runner.as_mut() else { return Ok(None) };
        let timestamps = self.timer.as_mut().and_then(|t| t.begin_passes(runner.kinds().len()));
        self.compositor.trace_graph(&self.gpu, encoder, runner, &frame, &graph.keyboard, timestamps);
        if let Some(timer) = &self.timer {
            timer.resolve(encoder);
        }
        graph.keyboard.frame_done();
        self.accumulated = 1;
        self.traced = Some(key);
        self.clock.frame_drawn();
        Ok(Some(size))
    }

    /// A key event for the graph's keyboard channel; true when the shader takes it (the
    /// viewer's own letter keys then do nothing: the game has them). Escape and the
    /// function keys stay the viewer's.
    pub(super) fn graph_key(&mut self, event: &KeyEvent) -> bool {
        let Some(graph) = self.graph.as_mut().filter(|g| g.reads_keyboard()) else { return false };
        let PhysicalKey::Code(key) = event.physical_key else { return false };
        if key == KeyCode::Escape || (KeyCode::F1..=KeyCode::F35).contains(&key) {
            return false;
        }
        let Some(code) = js_key_code(key) else { return false };
        match event.state {
            ElementState::Pressed => graph.keyboard.key_down(code),
            ElementState::Released => graph.keyboard.key_up(code),
        }
        self.repaint_now();
        true
    }

    /// The window lost the focus: its key releases will not come.
    pub(super) fn graph_focus_lost(&mut self) {
        if let Some(graph) = &mut self.graph {
            graph.keyboard.release_all();
        }
    }

    /// Files of the graph changed: rebuild what they belong to, and watch its files
    /// again (a manifest may name others now).
    pub(super) fn graph_files_changed(&mut self, paths: &[std::path::PathBuf]) {
        let Some(graph) = &mut self.graph else { return };
        graph.files_changed(&self.gpu, paths, &mut self.events);
        let files = graph.files();
        if files != self.reload.graph_files {
            self.reload.graph_files = files;
            self.reload.watch(&self.source);
        }
        self.repaint_now();
    }

    /// The clock's reset also clears the graph's buffers.
    pub(super) fn graph_reset(&mut self) {
        if let Some(runner) = self.graph.as_mut().and_then(|g| g.runner.as_mut()) {
            runner.reset();
        }
        self.traced = None;
    }
}
