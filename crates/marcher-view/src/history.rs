//! Undo and redo of parameter changes. The camera is not part of the history (moving
//! around is not an edit): undoing restores the parameters and keeps the current view.
//! A change is recorded once it has settled (no slider held), so one drag is one step.

use marcher_core::Scene;

/// Most steps kept.
pub const DEPTH: usize = 256;

/// The undo and redo stacks.
#[derive(Clone, Debug)]
pub struct History {
    undo: Vec<Scene>,
    redo: Vec<Scene>,
    committed: Scene,
}

/// `a` and `b` equal but for the camera.
fn same_parameters(a: &Scene, b: &Scene) -> bool {
    let mut b = b.clone();
    b.camera = a.camera.clone();
    *a == b
}

impl History {
    /// A history starting at `scene`, with nothing to undo.
    pub fn new(scene: &Scene) -> Self {
        History {
            undo: Vec::new(),
            redo: Vec::new(),
            committed: scene.clone(),
        }
    }

    /// Records `current` as a step if its parameters changed since the last step and the
    /// change has `settled` (no widget is being dragged).
    pub fn observe(&mut self, current: &Scene, settled: bool) {
        if settled && !same_parameters(&self.committed, current) {
            let previous = std::mem::replace(&mut self.committed, current.clone());
            self.undo.push(previous);
            if self.undo.len() > DEPTH {
                self.undo.remove(0);
            }
            self.redo.clear();
        }
    }

    /// Takes `current` as where the history stands, without a step (the timeline moved to
    /// another frame: not an edit).
    pub fn moved_to(&mut self, current: &Scene) {
        self.committed = current.clone();
    }

    /// Whether there is a step to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is a step to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Undoes the last step (recording an unsettled change first); keeps the camera.
    pub fn undo(&mut self, current: &mut Scene) -> bool {
        self.observe(current, true);
        let Some(previous) = self.undo.pop() else {
            return false;
        };
        let undone = std::mem::replace(&mut self.committed, previous);
        self.redo.push(undone);
        self.restore(current);
        true
    }

    /// Redoes the last undone step; keeps the camera.
    pub fn redo(&mut self, current: &mut Scene) -> bool {
        self.observe(current, true);
        let Some(next) = self.redo.pop() else {
            return false;
        };
        let undone = std::mem::replace(&mut self.committed, next);
        self.undo.push(undone);
        self.restore(current);
        true
    }

    fn restore(&self, current: &mut Scene) {
        let camera = current.camera.clone();
        *current = self.committed.clone();
        current.camera = camera;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_and_redo_walk_the_settled_changes_and_keep_the_camera() {
        let mut scene = Scene::default();
        let mut h = History::new(&scene);
        assert!(!h.undo(&mut scene));
        // One slider drag: many unsettled values, then the settled one.
        for i in 1..=10 {
            scene.material.exponent = 40.0 + i as f64;
            h.observe(&scene, false);
        }
        h.observe(&scene, true);
        scene.lighting.shadows = false;
        h.observe(&scene, true);
        // Camera moves are no step.
        scene.camera.eye = [1.0, 2.0, 3.0];
        h.observe(&scene, true);

        assert!(h.undo(&mut scene));
        assert!(scene.lighting.shadows && scene.material.exponent == 50.0);
        assert_eq!(scene.camera.eye, [1.0, 2.0, 3.0], "undo keeps the view");
        assert!(h.undo(&mut scene));
        assert_eq!(scene.material.exponent, 40.0, "the whole drag is one step");
        assert!(!h.undo(&mut scene));
        assert!(h.redo(&mut scene));
        assert_eq!(scene.material.exponent, 50.0);
        assert!(h.redo(&mut scene));
        assert!(!scene.lighting.shadows);
        assert!(!h.redo(&mut scene));
    }

    #[test]
    fn a_new_change_clears_the_redo_steps_and_unsettled_changes_can_be_undone() {
        let mut scene = Scene::default();
        let mut h = History::new(&scene);
        scene.march.max_steps = 100;
        h.observe(&scene, true);
        assert!(h.undo(&mut scene));
        scene.march.max_steps = 200;
        h.observe(&scene, true);
        assert!(!h.can_redo());
        // Still being dragged when undo is pressed: the drag is recorded, then undone.
        scene.march.max_steps = 300;
        h.observe(&scene, false);
        assert!(h.undo(&mut scene));
        assert_eq!(scene.march.max_steps, 200);
    }

    #[test]
    fn the_history_is_bounded() {
        let mut scene = Scene::default();
        let mut h = History::new(&scene);
        for i in 0..(DEPTH + 50) {
            scene.march.max_steps = 10 + i as u32;
            h.observe(&scene, true);
        }
        let mut undone = 0;
        while h.undo(&mut scene) {
            undone += 1;
        }
        assert_eq!(undone, DEPTH);
    }
}
