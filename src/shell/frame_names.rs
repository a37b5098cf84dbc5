//! The frame names the guidance node's outputs carry.

use adaptive_los_logic::frames::{BodyFrame, WorldFrame};

/// The frame names the outputs carry: the inputs' own names when they use
/// the output convention, else `ned`/`map` and `base_link_frd`/`base_link`.
#[derive(Debug, Default)]
pub(super) struct FrameNames {
    world: String,
    body: String,
}

impl FrameNames {
    pub(super) fn world_id(&self, frame: WorldFrame) -> &str {
        if !self.world.is_empty() && WorldFrame::of(&self.world, frame) == frame {
            &self.world
        } else {
            frame.default_id()
        }
    }

    pub(super) fn body_id(&self, frame: WorldFrame) -> &str {
        let wanted = match frame {
            WorldFrame::Ned => BodyFrame::Frd,
            WorldFrame::Enu => BodyFrame::Flu,
        };
        if !self.body.is_empty() && BodyFrame::of(&self.body, wanted) == wanted {
            &self.body
        } else if wanted == BodyFrame::Frd {
            "base_link_frd"
        } else {
            "base_link"
        }
    }

    pub(super) fn saw_world(&mut self, id: &str) {
        if !id.is_empty() && self.world != id {
            self.world = id.to_string();
        }
    }

    pub(super) fn saw_body(&mut self, id: &str) {
        if !id.is_empty() && self.body != id {
            self.body = id.to_string();
        }
    }
}
