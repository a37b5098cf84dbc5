//! `vessel_sim_node` (node `vessel_sim`): a kinematic vessel in a constant
//! current that follows the guidance references, for closing the loop over
//! ROS 2. See the README for topics and parameters.

fn main() {
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or(adaptive_los::shell::DEFAULT_LOG_FILTER),
    )
    .init();
    if let Err(e) = adaptive_los::shell::sim_main(std::env::args()) {
        eprintln!("vessel_sim_node: {e}");
        std::process::exit(e.exit_code());
    }
}
