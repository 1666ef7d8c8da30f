"""Derived run config of one job: the base config with absolute paths and the
variant's overrides merged in (YAML merge, manifest.deep_merge).

Paths: every string value of a key named `path`, `dir` or ending in `path`
(native `imu.path`, `truth.path`, `odometer.path`, `output.dir`; original
layout `imupath`, `outputpath`) that is relative is made absolute from the
base config's folder, so the derived file works from the job's folder.
"""
import os

import yaml

from manifest import deep_merge


def _absolute(node, base):
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if (isinstance(v, str) and isinstance(k, str) and (k in ("path", "dir") or k.endswith("path"))
                    and v and not os.path.isabs(v) and not v.startswith("~")):
                v = os.path.normpath(os.path.join(base, v))
            out[k] = _absolute(v, base)
        return out
    if isinstance(node, list):
        return [_absolute(v, base) for v in node]
    return node


def derive(base_path, overrides):
    """The merged config (a dict)."""
    with open(base_path) as f:
        try:
            base = yaml.safe_load(f) or {}
        except yaml.YAMLError as e:
            raise ValueError("%s: YAML syntax error: %s" % (base_path, e))
    if not isinstance(base, dict):
        raise ValueError("%s: a run config must be a mapping" % base_path)
    return deep_merge(_absolute(base, os.path.dirname(os.path.abspath(base_path))), overrides)


def write(base_path, overrides, out_path, header=""):
    cfg = derive(base_path, overrides)
    os.makedirs(os.path.dirname(os.path.abspath(out_path)), exist_ok=True)
    with open(out_path, "w") as f:
        f.write("# derived by workflow/scripts/derive_config.py from %s\n" % os.path.abspath(base_path))
        if header:
            f.write("# %s\n" % header)
        yaml.safe_dump(cfg, f, default_flow_style=None, sort_keys=False)
    return cfg
