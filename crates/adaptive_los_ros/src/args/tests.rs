//! Tests of the ROS argument parser.

use std::io::Write;

use super::*;

fn parse(args: &[&str]) -> RosArgs {
    RosArgs::parse(args.iter().copied(), "guidance", "/").unwrap()
}

fn parse_err(args: &[&str]) -> ArgsError {
    RosArgs::parse(args.iter().copied(), "guidance", "/").unwrap_err()
}

fn temp_yaml(text: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::NamedTempFile::new().unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f
}

#[test]
fn no_ros_args() {
    let a = parse(&["prog", "--scenario", "x.yaml"]);
    assert_eq!(a.node_name, "guidance");
    assert_eq!(a.namespace, "/");
    assert_eq!(a.fully_qualified_name(), "/guidance");
    assert_eq!(a.rest, ["prog", "--scenario", "x.yaml"]);
    assert!(a.params.is_empty() && a.remaps.is_empty());
}

#[test]
fn splits_program_and_ros_args() {
    let a = parse(&[
        "prog",
        "--a",
        "--ros-args",
        "-p",
        "gain:=2.0",
        "--param",
        "n:=3",
        "--",
        "--b",
        "--",
        "--c",
    ]);
    assert_eq!(a.rest, ["prog", "--a", "--b", "--", "--c"]);
    assert_eq!(a.param("gain"), Some(&ParamValue::Double(2.0)));
    assert_eq!(a.param("n"), Some(&ParamValue::Integer(3)));
}

#[test]
fn parameter_values_are_yaml() {
    let a = parse(&[
        "p",
        "--ros-args",
        "-p",
        "b:=true",
        "-p",
        "s:=hello",
        "-p",
        "q:='5'",
        "-p",
        "arr:=[1.0, 2.0]",
        "-p",
        "ia:=[1,2]",
        "-p",
        "e:=",
        "-p",
        "los.lookahead:=4.5",
    ]);
    assert_eq!(a.param("b"), Some(&ParamValue::Bool(true)));
    assert_eq!(a.param("s"), Some(&ParamValue::String("hello".into())));
    assert_eq!(a.param("q"), Some(&ParamValue::String("5".into())));
    assert_eq!(
        a.param("arr"),
        Some(&ParamValue::DoubleArray(vec![1.0, 2.0]))
    );
    assert_eq!(a.param("ia"), Some(&ParamValue::IntegerArray(vec![1, 2])));
    assert_eq!(a.param("e"), Some(&ParamValue::String(String::new())));
    assert_eq!(a.param("los.lookahead"), Some(&ParamValue::Double(4.5)));
}

#[test]
fn node_and_namespace_remaps() {
    let a = parse(&[
        "p",
        "--ros-args",
        "-r",
        "__ns:=/vessel",
        "-r",
        "__node:=lead",
    ]);
    assert_eq!(a.node_name, "lead");
    assert_eq!(a.namespace, "/vessel");
    assert_eq!(a.fully_qualified_name(), "/vessel/lead");
    let b = parse(&[
        "p",
        "--ros-args",
        "--remap",
        "__name:=x",
        "-r",
        "__ns:=rel/",
    ]);
    assert_eq!(b.fully_qualified_name(), "/rel/x");
    // A node-specific rule for another node is ignored.
    let c = parse(&[
        "p",
        "--ros-args",
        "-r",
        "other:__node:=x",
        "-r",
        "guidance:__ns:=/g",
    ]);
    assert_eq!(c.fully_qualified_name(), "/g/guidance");
}

#[test]
fn params_file_then_cli_overrides() {
    let f = temp_yaml(
        "/**:\n  ros__parameters:\n    gain: 1.0\n    use_sim_time: true\n\
         /vessel/guidance:\n  ros__parameters:\n    gain: 2.0\n    rate: 10\n",
    );
    let path = f.path().to_str().unwrap();
    let a = RosArgs::parse(
        [
            "p",
            "--ros-args",
            "-p",
            "gain:=3.0",
            "--params-file",
            path,
            "-r",
            "__ns:=/vessel",
        ],
        "guidance",
        "/",
    )
    .unwrap();
    // Files first (wildcard, then exact), then -p, even though -p came first.
    let names: Vec<(&str, &ParamSource)> = a
        .params
        .iter()
        .map(|p| (p.name.as_str(), &p.source))
        .collect();
    assert_eq!(names.len(), 5);
    assert_eq!(names[4], ("gain", &ParamSource::CommandLine));
    assert_eq!(a.param("gain"), Some(&ParamValue::Double(3.0)));
    assert_eq!(a.param("rate"), Some(&ParamValue::Integer(10)));
    assert_eq!(a.param("use_sim_time"), Some(&ParamValue::Bool(true)));
    assert_eq!(
        a.effective_params(),
        vec![
            ("gain".to_string(), ParamValue::Double(3.0)),
            ("use_sim_time".to_string(), ParamValue::Bool(true)),
            ("rate".to_string(), ParamValue::Integer(10)),
        ]
    );

    // In the root namespace only the wildcard entry applies.
    let b = RosArgs::parse(["p", "--ros-args", "--params-file", path], "guidance", "/").unwrap();
    assert_eq!(b.param("gain"), Some(&ParamValue::Double(1.0)));
    assert_eq!(b.param("rate"), None);
}

#[test]
fn later_params_file_wins() {
    let f1 = temp_yaml("guidance:\n  ros__parameters:\n    a: 1\n    b: 1\n");
    let f2 = temp_yaml("/**:\n  ros__parameters:\n    a: 2\n");
    let a = RosArgs::parse(
        [
            "p",
            "--ros-args",
            "--params-file",
            f1.path().to_str().unwrap(),
            "--params-file",
            f2.path().to_str().unwrap(),
        ],
        "guidance",
        "/",
    )
    .unwrap();
    assert_eq!(a.param("a"), Some(&ParamValue::Integer(2)));
    assert_eq!(a.param("b"), Some(&ParamValue::Integer(1)));
}

#[test]
fn topic_resolution_and_remaps() {
    let a = parse(&[
        "p",
        "--ros-args",
        "-r",
        "__ns:=/v",
        "-r",
        "in:=/global_in",
        "-r",
        "/abs/x:=y",
        "-r",
        "~/priv:=/p",
        "-r",
        "other:out:=/never",
    ]);
    assert_eq!(a.resolve_topic("in").unwrap(), "/global_in");
    assert_eq!(a.resolve_topic("/v/in").unwrap(), "/global_in");
    assert_eq!(a.resolve_topic("/abs/x").unwrap(), "/v/y");
    assert_eq!(a.resolve_topic("~/priv").unwrap(), "/p");
    assert_eq!(a.resolve_topic("/v/guidance/priv").unwrap(), "/p");
    assert_eq!(a.resolve_topic("out").unwrap(), "/v/out");
    assert_eq!(a.resolve_topic("/plain").unwrap(), "/plain");
    assert!(a.resolve_topic("bad//name").is_err());

    // First matching rule wins.
    let b = parse(&["p", "--ros-args", "-r", "x:=/first", "-r", "x:=/second"]);
    assert_eq!(b.resolve_topic("x").unwrap(), "/first");
    assert_eq!(b.resolve_topic("/x").unwrap(), "/first");
}

#[test]
fn ignored_and_logging_flags() {
    let a = parse(&[
        "p",
        "--ros-args",
        "--log-level",
        "debug",
        "--disable-rosout-logs",
        "--enable-stdout-logs",
        "-e",
        "/enc",
        "--log-config-file",
        "f",
    ]);
    assert_eq!(a.log_level, ["debug"]);
    assert_eq!(a.rosout_logs, Some(false));
    assert_eq!(a.enclave.as_deref(), Some("/enc"));
    assert_eq!(a.rest, ["p"]);
    let b = parse(&["p", "--ros-args", "--enclave", "/a", "--enclave", "/b"]);
    assert_eq!(b.enclave.as_deref(), Some("/b"));
    assert_eq!(parse(&["p"]).enclave, None);
}

#[test]
fn errors() {
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-p"]),
        ArgsError::MissingValue { .. }
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "--bogus"]),
        ArgsError::Unknown(_)
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-p", "gain=2"]),
        ArgsError::BadParamRule(_)
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-p", ":=2"]),
        ArgsError::BadParamRule(_)
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-p", "a:=[1, x]"]),
        ArgsError::BadParamValue { .. }
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-r", "a=b"]),
        ArgsError::BadRemap { .. }
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-r", "__foo:=b"]),
        ArgsError::BadRemap { .. }
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-r", "a:=b//c"]),
        ArgsError::BadRemap { .. }
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-r", "__node:=1x"]),
        ArgsError::Name(_)
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "-r", "__ns:=/a-b"]),
        ArgsError::Name(_)
    ));
    assert!(matches!(
        parse_err(&["p", "--ros-args", "--params-file", "/nonexistent.yaml"]),
        ArgsError::ParamsFile(_)
    ));
    let msg = parse_err(&["p", "--ros-args", "--bogus"]).to_string();
    assert!(msg.contains("--bogus"), "{msg}");
}

#[test]
fn node_specific_param() {
    let a = parse(&["p", "--ros-args", "-p", "guidance:x:=1", "-p", "sim:y:=2"]);
    assert_eq!(a.param("x"), Some(&ParamValue::Integer(1)));
    assert_eq!(a.param("y"), None);
}

#[test]
fn non_utf8_is_rejected() {
    use std::os::unix::ffi::OsStringExt;
    let bad = std::ffi::OsString::from_vec(vec![0x66, 0xff]);
    let e = RosArgs::parse_os([std::ffi::OsString::from("p"), bad], "guidance", "/").unwrap_err();
    assert!(matches!(e, ArgsError::NotUtf8(_)));
}

#[test]
fn fleet_members_take_their_own_namespace_parameters_and_remaps() {
    let f = temp_yaml(
        "/**/guidance:\n  ros__parameters:\n    gain: 1.0\n\
         /boat2/guidance:\n  ros__parameters:\n    gain: 2.0\n",
    );
    let path = f.path().to_str().unwrap();
    let argv = |extra: &[&'static str]| {
        let mut v = vec!["p", "--fleet", "boat1,boat2", "--ros-args", "--params-file"];
        v.push(path);
        v.extend_from_slice(extra);
        v.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let extra = [
        "-p",
        "/boat1/guidance:rate:=5",
        "-r",
        "/boat2/guidance:out:=/shared/out",
    ];
    let one = RosArgs::parse_member(argv(&extra), "guidance", "boat1").unwrap();
    let two = RosArgs::parse_member(argv(&extra), "guidance", "boat2").unwrap();
    assert_eq!(one.fully_qualified_name(), "/boat1/guidance");
    assert_eq!(two.fully_qualified_name(), "/boat2/guidance");
    assert_eq!(one.logger_name(), "boat1.guidance");
    // The wildcard section for all, the exact one for boat2 only.
    assert_eq!(one.param("gain"), Some(&ParamValue::Double(1.0)));
    assert_eq!(two.param("gain"), Some(&ParamValue::Double(2.0)));
    // A -p and a remap prefixed with one member's name are that member's.
    assert_eq!(one.param("rate"), Some(&ParamValue::Integer(5)));
    assert_eq!(two.param("rate"), None);
    assert_eq!(one.resolve_topic("out").unwrap(), "/boat1/out");
    assert_eq!(two.resolve_topic("out").unwrap(), "/shared/out");
    // Program arguments stay for the program.
    assert_eq!(one.rest, ["p", "--fleet", "boat1,boat2"]);

    // Under a namespace `__ns` gives.
    let nested = RosArgs::parse_member(
        ["p", "--ros-args", "-r", "__ns:=/fleet"],
        "guidance",
        "boat7",
    )
    .unwrap();
    assert_eq!(nested.fully_qualified_name(), "/fleet/boat7/guidance");

    for bad in ["", "a/b", "7boat", "bo-at"] {
        let e = RosArgs::parse_member(["p"], "guidance", bad).unwrap_err();
        assert!(matches!(e, ArgsError::FleetMember { .. }), "{bad}: {e}");
    }
}
