"""A DDS-Security keystore in the SROS2 layout, made with the openssl command line (the tests'
stand-in for ``ros2 security create_keystore`` / ``create_enclave``, which need sros2): one CA
for identities and permissions, the governance of sros2's default (no unauthenticated
participants, everything encrypted), and per enclave an identity and permissions that allow
every topic and service, as sros2's default policy does.

    KEYSTORE/public/ca.cert.pem, KEYSTORE/private/ca.key.pem
    KEYSTORE/enclaves/governance.xml, .p7s
    KEYSTORE/enclaves/<enclave>/{cert,key,identity_ca.cert,permissions_ca.cert}.pem,
                                {governance,permissions}.p7s, permissions.xml
"""

from __future__ import annotations

import datetime
import shutil
import subprocess
from pathlib import Path

GOVERNANCE = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id>{domain}</id></domains>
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

PERMISSIONS = """<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="{enclave}">
      <subject_name>CN={enclave}</subject_name>
      <validity><not_before>{start}</not_before><not_after>{end}</not_after></validity>
      <allow_rule>
        <domains><id>{domain}</id></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
"""


def openssl(*args) -> str:
    p = subprocess.run(["openssl", *map(str, args)], capture_output=True, text=True)
    if p.returncode:
        raise RuntimeError(f"openssl {' '.join(map(str, args))}: {p.stderr.strip()}")
    return p.stdout + p.stderr


def have_openssl() -> bool:
    return shutil.which("openssl") is not None


def _key(path: Path) -> None:
    openssl("genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", path)


def _sign(ca: Path, ca_key: Path, xml: Path) -> None:
    openssl("smime", "-sign", "-text", "-md", "sha256", "-in", xml, "-signer", ca, "-inkey", ca_key,
            "-out", xml.with_suffix(".p7s"))


def make_keystore(root: Path, domain: int, enclaves) -> Path:
    """A keystore at ``root`` for DDS domain ``domain`` with the given enclaves (``/a/b``)."""
    pub, priv, encl = root / "public", root / "private", root / "enclaves"
    for d in (pub, priv, encl):
        d.mkdir(parents=True)
    ca, ca_key = pub / "ca.cert.pem", priv / "ca.key.pem"
    _key(ca_key)
    openssl("req", "-x509", "-new", "-key", ca_key, "-subj", "/CN=sros2CA", "-days", "30", "-sha256",
            "-addext", "basicConstraints=critical,CA:TRUE,pathlen:1", "-out", ca)
    (encl / "governance.xml").write_text(GOVERNANCE.format(domain=domain))
    _sign(ca, ca_key, encl / "governance.xml")
    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    for name in enclaves:
        d = encl / name.strip("/")
        d.mkdir(parents=True)
        _key(d / "key.pem")
        openssl("req", "-new", "-key", d / "key.pem", "-subj", "/CN=" + name.replace("/", "\\/"), "-out", d / "req.csr")
        openssl("x509", "-req", "-in", d / "req.csr", "-CA", ca, "-CAkey", ca_key, "-CAcreateserial",
                "-days", "30", "-sha256", "-out", d / "cert.pem")
        (d / "req.csr").unlink()
        for link in ("identity_ca.cert.pem", "permissions_ca.cert.pem"):
            shutil.copy(ca, d / link)
        shutil.copy(encl / "governance.p7s", d / "governance.p7s")
        (d / "permissions.xml").write_text(PERMISSIONS.format(
            enclave=name, domain=domain, start=now.isoformat(), end=(now + datetime.timedelta(days=30)).isoformat()))
        _sign(ca, ca_key, d / "permissions.xml")
    return root
