#!/usr/bin/env python3
"""Make an SROS2 keystore for the guidance and sim nodes (and a read-only
monitor and a mission planner), in the layout `ros2 security create_keystore` / `create_enclave`
write, from an sros2 policy (default msg_config/security/policy.xml):

    KEYSTORE/
      public/    ca.cert.pem; identity_ca.cert.pem, permissions_ca.cert.pem -> ca.cert.pem
      private/   ca.key.pem;  identity_ca.key.pem,  permissions_ca.key.pem  -> ca.key.pem
      enclaves/  governance.xml, governance.p7s (signed by the permissions CA)
        vessel/los_guidance/  cert.pem key.pem permissions.xml permissions.p7s
                              identity_ca.cert.pem permissions_ca.cert.pem governance.p7s (links)
        vessel/vessel_sim/ ...  vessel/monitor/ ...  vessel/planner/ ...

Keys are ECDSA P-256 (unencrypted PKCS#8, as sros2 writes them); a
certificate's subject is CN=<enclave>, the grant's subject_name the same;
documents are S/MIME signed (detached, text), as DDS Security requires.
Only the standard library and the `openssl` command are used.

    python3 launch_scripts/sros2_keystore.py /tmp/keystore
    ROS_SECURITY_ENABLE=true ROS_SECURITY_STRATEGY=Enforce ROS_SECURITY_KEYSTORE=/tmp/keystore \\
        guidance_node --ros-args --enclave /vessel/los_guidance

An existing keystore keeps its CA (and separate identity and permissions
CAs, if it has them); enclaves are (re)made. Only ALLOW rules of <topics>
and <services> are read; a policy with DENY rules or <actions> is refused.
`--namespace /boat7` moves every /vessel name (enclaves and profiles) to
/boat7.
"""

import argparse
import datetime
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DEFAULT_POLICY = REPO / "msg_config" / "security" / "policy.xml"
# rcl's ROS_DOMAIN_ID range; the governance covers all of it.
MAX_DOMAIN_ID = 232
DISCOVERY_TOPIC = "ros_discovery_info"

GOVERNANCE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>{max_domain}</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
"""


def openssl(*args):
    r = subprocess.run(["openssl", *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"openssl {' '.join(args)} failed:\n{r.stderr}")


def resolve(name, ns, node):
    """A ROS name in a profile, fully qualified (rcl's rules)."""
    fqn = ns.rstrip("/") + "/" + node
    if name.startswith("/"):
        return name
    if name == "~":
        return fqn
    if name.startswith("~/"):
        return fqn + name[1:]
    return ns.rstrip("/") + "/" + name


def dds_rules(enclave, namespace_from, namespace_to):
    """(publish, subscribe) DDS topic names of one policy enclave."""
    publish, subscribe = {DISCOVERY_TOPIC}, {DISCOVERY_TOPIC}
    for profile in enclave.iter("profile"):
        # Reading only ALLOW would grant more than a policy whose DENY
        # narrows a wildcard ALLOW: refuse what is not understood.
        for rules in profile:
            if rules.tag not in ("topics", "services") or "DENY" in rules.attrib.values():
                sys.exit(f"{enclave.get('path')}: only <topics>/<services> ALLOW rules are supported, "
                         f"not <{rules.tag} {' '.join(f'{k}={v!r}' for k, v in rules.attrib.items())}>")
        ns = move_ns(profile.get("ns", "/"), namespace_from, namespace_to)
        node = profile.get("node")
        for topics in profile.findall("topics"):
            names = [resolve(t.text.strip(), ns, node) for t in topics.findall("topic")]
            if topics.get("publish") == "ALLOW":
                publish.update("rt" + n for n in names)
            if topics.get("subscribe") == "ALLOW":
                subscribe.update("rt" + n for n in names)
        for services in profile.findall("services"):
            names = [resolve(s.text.strip(), ns, node) for s in services.findall("service")]
            if services.get("reply") == "ALLOW":
                subscribe.update(f"rq{n}Request" for n in names)
                publish.update(f"rr{n}Reply" for n in names)
            if services.get("request") == "ALLOW":
                publish.update(f"rq{n}Request" for n in names)
                subscribe.update(f"rr{n}Reply" for n in names)
    return sorted(publish), sorted(subscribe)


def move_ns(name, old, new):
    if old == new:
        return name
    if name == old or name.startswith(old.rstrip("/") + "/"):
        return new.rstrip("/") + name[len(old.rstrip("/")):]
    return name


def permissions_xml(enclave_name, publish, subscribe, domains, not_before, not_after):
    def topics(names):
        return "\n".join(f"              <topic>{n}</topic>" for n in names)

    ids = "".join(f"<id>{d}</id>" for d in domains)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{enclave_name}">
      <subject_name>CN={enclave_name}</subject_name>
      <validity>
        <not_before>{not_before}</not_before>
        <not_after>{not_after}</not_after>
      </validity>
      <allow_rule>
        <domains>{ids}</domains>
        <publish>
          <topics>
{topics(publish)}
          </topics>
        </publish>
        <subscribe>
          <topics>
{topics(subscribe)}
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"""


def subject(cn):
    """openssl's -subj for CN=cn (an enclave name has slashes to escape)."""
    return "/CN=" + cn.replace("/", "\\/")


def sign(ks, xml_path, out_path):
    openssl("smime", "-sign", "-text", "-in", str(xml_path), "-out", str(out_path),
            "-signer", str(ks / "public" / "permissions_ca.cert.pem"),
            "-inkey", str(ks / "private" / "permissions_ca.key.pem"))


def link(target, at):
    if at.is_symlink() or at.exists():
        at.unlink()
    at.symlink_to(os.path.relpath(target, at.parent))


def make_ca(ks, days, name):
    (ks / "public").mkdir(parents=True, exist_ok=True)
    (ks / "private").mkdir(parents=True, exist_ok=True)
    (ks / "enclaves").mkdir(parents=True, exist_ok=True)
    key, cert = ks / "private" / "ca.key.pem", ks / "public" / "ca.cert.pem"
    if not (key.exists() and cert.exists()):
        openssl("genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", str(key))
        os.chmod(key, 0o600)
        openssl("req", "-new", "-x509", "-sha256", "-key", str(key), "-out", str(cert),
                "-days", str(days), "-subj", subject(name))
    for kind in ("identity_ca", "permissions_ca"):
        # A keystore's own (separate) identity and permissions CAs stay.
        for target, at in ((cert, ks / "public" / f"{kind}.cert.pem"), (key, ks / "private" / f"{kind}.key.pem")):
            if not at.exists():
                link(target, at)
    gov = ks / "enclaves" / "governance.xml"
    if not gov.exists():
        gov.write_text(GOVERNANCE.format(max_domain=MAX_DOMAIN_ID))
    sign(ks, gov, ks / "enclaves" / "governance.p7s")


def make_enclave(ks, name, publish, subscribe, domains, days):
    d = ks / "enclaves" / name.strip("/")
    d.mkdir(parents=True, exist_ok=True)
    key, cert = d / "key.pem", d / "cert.pem"
    openssl("genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", str(key))
    os.chmod(key, 0o600)
    with tempfile.TemporaryDirectory() as tmp:
        csr = Path(tmp) / "req.csr"
        openssl("req", "-new", "-sha256", "-key", str(key), "-out", str(csr), "-subj", subject(name))
        openssl("x509", "-req", "-sha256", "-in", str(csr), "-out", str(cert), "-days", str(days),
                "-CA", str(ks / "public" / "identity_ca.cert.pem"),
                "-CAkey", str(ks / "private" / "identity_ca.key.pem"), "-set_serial",
                str(int.from_bytes(os.urandom(8), "big")))
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0, tzinfo=None)
    until = now + datetime.timedelta(days=days)
    perm = d / "permissions.xml"
    perm.write_text(permissions_xml(name, publish, subscribe, domains, now.isoformat(), until.isoformat()))
    sign(ks, perm, d / "permissions.p7s")
    link(ks / "public" / "identity_ca.cert.pem", d / "identity_ca.cert.pem")
    link(ks / "public" / "permissions_ca.cert.pem", d / "permissions_ca.cert.pem")
    link(ks / "enclaves" / "governance.p7s", d / "governance.p7s")
    return d


def parse_domains(text):
    if text is None:
        text = os.environ.get("ROS_DOMAIN_ID") or "0"
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        try:
            lo, hi = int(lo), int(hi or lo)
        except ValueError:
            sys.exit(f"bad domain {part!r}: give ids like 0 or 3,5 or 0-232")
        if not 0 <= lo <= hi <= MAX_DOMAIN_ID:
            sys.exit(f"bad domain {part!r}: ids are 0..{MAX_DOMAIN_ID}")
        out.extend(range(lo, hi + 1))
    return sorted(set(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("keystore", type=Path)
    ap.add_argument("--policy", type=Path, default=DEFAULT_POLICY, help="sros2 policy (default %(default)s)")
    ap.add_argument("--enclave", action="append", help="only this enclave of the policy (repeatable)")
    ap.add_argument("--namespace", default="/vessel", help="move /vessel names here (default: keep)")
    ap.add_argument("--domain", help="domain ids the permissions allow: 0 or 3,5 or 0-232 "
                    "(default ROS_DOMAIN_ID, else 0, as sros2)")
    ap.add_argument("--days", type=int, default=3650, help="validity of certificates and grants")
    ap.add_argument("--ca-name", default="sros2CA", help="CA subject CN (default %(default)s)")
    a = ap.parse_args()
    if not a.namespace.startswith("/"):
        sys.exit("--namespace must be absolute, like /boat7")
    domains = parse_domains(a.domain)
    policy = ET.parse(a.policy).getroot()
    ks = a.keystore.resolve()
    make_ca(ks, a.days, a.ca_name)
    made, wanted = 0, set(a.enclave or ())
    for enclave in policy.iter("enclave"):
        name = move_ns(enclave.get("path"), "/vessel", a.namespace)
        if wanted and name not in wanted:
            continue
        publish, subscribe = dds_rules(enclave, "/vessel", a.namespace)
        d = make_enclave(ks, name, publish, subscribe, domains, a.days)
        print(f"enclave {name}: {d} ({len(publish)} publish, {len(subscribe)} subscribe rules)")
        made += 1
    if wanted and made < len(wanted):
        sys.exit(f"not every --enclave is in {a.policy}")


if __name__ == "__main__":
    main()
