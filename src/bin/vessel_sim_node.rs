//! `vessel_sim_node` (node `vessel_sim`): a simulated vessel in a constant
//! current that follows the guidance references, for closing the loop over
//! ROS 2. `--help` lists its topics and parameters.

// No panics on input or config paths: `?` and typed errors instead (tests
// may unwrap).
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

fn main() {
    use adaptive_los::shell::{exit_with, sim_main};
    exit_with("vessel_sim_node", sim_main(std::env::args()))
}
