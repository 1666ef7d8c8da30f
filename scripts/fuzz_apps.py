#!/usr/bin/python3
"""Whole-program mutation fuzz of wheelins_run and wheelins_import_wid.

Each run takes the base inputs, applies one to three random mutations, runs
the program (normally the sanitizer build, scripts/run_sanitized_tests.sh)
with a timeout, and classifies the result:

  crash      killed by a signal, or a sanitizer report / uncaught exception
             (AddressSanitizer, UndefinedBehaviorSanitizer "runtime error",
             LeakSanitizer, "terminate called")
  hang       still running at --timeout
  garbage    exit 0, but an output file holds NUL bytes or a non-finite
             number (text "nan"/"inf", or a non-finite float64 in imu.bin)
  error      non-zero exit with a message on stderr (the clean rejection)
  success    exit 0, finite outputs

Base inputs (copied, never modified in place):
  wheelins_run:        data/generated/smoke/wheel_imu.{yaml,bin} and truth.txt,
                       cut to the first --imu_records records (20 s) so that a
                       run takes about a second under ASan;
  wheelins_import_wid: the WID trial --wid_trial (GNSS.csv, IMU2.csv, CAR.csv;
                       never committed) and tests/data/wid_sample/ (GNSS.csv,
                       IMU_bad.csv as IMU2.csv).
Mutations: binary IMU records set to extreme / non-finite values, time gaps,
reversed or repeated timestamps, truncation, deleted or repeated records, bit
flips; config lines with changed values (0, negative, 1e300, .nan, words),
deleted or duplicated lines (duplicate keys), paths replaced by folders;
CSV fields set to extreme / non-finite / empty values, lines deleted, repeated
or swapped, clock jumps; truth rows changed or cut.

Every non-clean case (crash, hang, garbage) is saved under OUT/cases/ with
its inputs, the command (cmd.txt) and stderr, to reproduce it. The counts go
to stdout and OUT/summary.json. docs/fuzzing.md has the measured counts.

  /usr/bin/python3 scripts/fuzz_apps.py --build build/asan --minutes 10 --out /tmp/fuzz_apps
"""
import argparse
import json
import math
import os
import random
import re
import shutil
import signal
import struct
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RECORD = 56  # 7 little-endian float64: t, gyro xyz, accel xyz (docs/formats.md)
EXTREME = [1e300, -1e300, 5.69e307, -5.69e307, 1.7976931348623157e308, 1e56, 1e50, -1e50,
           1e20, 1e10, -1e10, 1e6, 5e-324, -0.0, 0.0,
           float('nan'), float('inf'), float('-inf')]
YAML_VALUES = ['0', '-1', '-0.5', '1e300', '-1e300', '1e-300', '.nan', '.inf', '-.inf', 'abc',
               '""', '[]', '{}', '[1, 2]', '[1, 2, 3, 4]', '99999999999', 'true', '~', '1e20',
               '[.nan, 0, 0]', '[1e300, 0, 0]', '0x10', '3 # c', "'5'"]
CSV_VALUES = ['1e300', '-1e300', '1e20', '-1e20', 'nan', 'NaN', 'inf', '-inf', '', 'x', '0',
              '4294967295', '-1', '1e-320', '5.69e307', '91', '-181', '1e9']
SANITIZER = re.compile(rb'AddressSanitizer|UndefinedBehaviorSanitizer|runtime error:|'
                       rb'LeakSanitizer|terminate called|Segmentation fault|double free|'
                       rb'stack smashing|\*\*\* Check failure')
NON_FINITE = re.compile(rb'(?<![A-Za-z_])[-+]?(nan|inf|infinity)(?![A-Za-z_])', re.IGNORECASE)
MAX_SAVED = 25  # cases saved per class


# ----------------------------------------------------------------------------
# mutations
# ----------------------------------------------------------------------------
def mutate_imu(data, rng):
    n = len(data) // RECORD
    kind = rng.choice(['value', 'value', 'value', 'burst', 'gap', 'backwards', 'repeat_t',
                       'truncate', 'delete', 'duplicate', 'bitflip', 'empty'])
    b = bytearray(data)
    if n == 0 or kind == 'empty':
        return b'', 'imu: empty file'
    k = rng.randrange(n)
    if kind == 'value':
        field = rng.randrange(7)
        v = rng.choice(EXTREME)
        struct.pack_into('<d', b, k * RECORD + 8 * field, v)
        return bytes(b), 'imu: record %d field %d = %r' % (k + 1, field, v)
    if kind == 'burst':
        field = rng.randrange(1, 7)
        v = rng.choice(EXTREME)
        m = rng.randint(2, 200)
        for r in range(k, min(n, k + m)):
            struct.pack_into('<d', b, r * RECORD + 8 * field, v)
        return bytes(b), 'imu: records %d..%d field %d = %r' % (k + 1, k + m, field, v)
    if kind == 'gap':
        d = rng.choice([0.15, 0.5, 2.0, 10.0, 100.0, 1e6])
        for r in range(k, n):
            t, = struct.unpack_from('<d', b, r * RECORD)
            struct.pack_into('<d', b, r * RECORD, t + d)
        return bytes(b), 'imu: gap of %g s before record %d' % (d, k + 1)
    if kind == 'backwards':
        d = rng.choice([0.001, 1.0, 1000.0])
        t, = struct.unpack_from('<d', b, k * RECORD)
        struct.pack_into('<d', b, k * RECORD, t - d)
        return bytes(b), 'imu: record %d time - %g s' % (k + 1, d)
    if kind == 'repeat_t' and k > 0:
        b[k * RECORD:k * RECORD + 8] = b[(k - 1) * RECORD:(k - 1) * RECORD + 8]
        return bytes(b), 'imu: record %d repeats the previous time' % (k + 1)
    if kind == 'truncate':
        cut = rng.randrange(len(b))
        return bytes(b[:cut]), 'imu: truncated at byte %d' % cut
    if kind == 'delete':
        m = rng.randint(1, 500)
        return bytes(b[:k * RECORD] + b[(k + m) * RECORD:]), 'imu: records %d..%d deleted' % (k + 1, k + m)
    if kind == 'duplicate':
        m = rng.randint(1, 50)
        chunk = b[k * RECORD:(k + m) * RECORD]
        return bytes(b[:k * RECORD] + chunk + b[k * RECORD:]), 'imu: records %d..%d repeated' % (k + 1, k + m)
    pos = rng.randrange(len(b))
    b[pos] ^= 1 << rng.randrange(8)
    return bytes(b), 'imu: bit flip at byte %d' % pos


def mutate_lines(text, rng, values, what, sep=None):
    """Line-oriented mutation of YAML (sep None) or CSV (sep ',') text."""
    lines = text.split('\n')
    if not lines:
        return text, what + ': empty'
    kind = rng.choice(['value', 'value', 'value', 'delete', 'duplicate', 'swap', 'truncate',
                       'bitflip', 'indent', 'unknown'])
    i = rng.randrange(len(lines))
    if kind == 'value':
        line = lines[i]
        if sep is None:
            m = re.match(r'^(\s*[^#:]+:\s*)(.*)$', line)
            if m and m.group(2).strip():
                lines[i] = m.group(1) + rng.choice(values)
                return '\n'.join(lines), '%s: line %d -> %r' % (what, i + 1, lines[i])
        else:
            fields = line.split(sep)
            if len(fields) > 1:
                j = rng.randrange(len(fields))
                fields[j] = rng.choice(values)
                lines[i] = sep.join(fields)
                return '\n'.join(lines), '%s: line %d field %d -> %r' % (what, i + 1, j + 1, fields[j])
        kind = 'delete'
    if kind == 'delete':
        m = rng.choice([1, 1, 1, 10, 200])
        del lines[i:i + m]
        return '\n'.join(lines), '%s: lines %d..%d deleted' % (what, i + 1, i + m)
    if kind == 'duplicate':
        lines.insert(i, lines[i])
        return '\n'.join(lines), '%s: line %d repeated' % (what, i + 1)
    if kind == 'swap':
        j = rng.randrange(len(lines))
        lines[i], lines[j] = lines[j], lines[i]
        return '\n'.join(lines), '%s: lines %d and %d swapped' % (what, i + 1, j + 1)
    if kind == 'truncate':
        cut = rng.randrange(max(1, len(text)))
        return text[:cut], '%s: truncated at char %d' % (what, cut)
    if kind == 'indent':
        lines[i] = '   ' + lines[i]
        return '\n'.join(lines), '%s: line %d indented' % (what, i + 1)
    if kind == 'unknown':
        lines.insert(i, 'fuzz_unknown_key: 1' if sep is None else '1,2,3')
        return '\n'.join(lines), '%s: line inserted at %d' % (what, i + 1)
    b = bytearray(text.encode('latin-1'))
    if not b:
        return text, what + ': empty'
    pos = rng.randrange(len(b))
    b[pos] = rng.randrange(256)
    return b.decode('latin-1'), '%s: byte %d set' % (what, pos)


def mutate_config_path(text, rng, work):
    """A path key replaced by a folder, a missing file or the config itself."""
    target = rng.choice([work, '/', os.path.join(work, 'missing.bin'), '/dev/null',
                         os.path.join(work, 'config.yaml')])
    keys = [m.start() for m in re.finditer(r'(?m)^\s*path:.*$', text)]
    if not keys:
        return text, 'config: no path key'
    start = rng.choice(keys)
    end = text.find('\n', start)
    end = len(text) if end < 0 else end
    line = text[start:end]
    new = line[:line.index('path:') + 5] + ' ' + target
    return text[:start] + new + text[end:], 'config: %r -> %r' % (line.strip(), new.strip())


def mutate_csv_clock(text, rng):
    """A jump of the DOT clock (SampleTimeFine, column 2) from a random row on."""
    lines = text.split('\n')
    header = next((i for i, l in enumerate(lines) if 'SampleTimeFine' in l), None)
    if header is None or header + 2 >= len(lines):
        return text, 'dot: no clock column'
    k = rng.randrange(header + 1, len(lines))
    d = rng.choice([10 ** 6, 10 ** 7, -5 * 10 ** 5, 2 ** 31])
    for i in range(k, len(lines)):
        f = lines[i].split(',')
        if len(f) > 2:
            try:
                f[1] = str((int(f[1].strip()) + d) % 2 ** 32)
            except ValueError:
                continue
            lines[i] = ','.join(f)
    return '\n'.join(lines), 'dot: clock + %d us from line %d' % (d, k + 1)


# ----------------------------------------------------------------------------
# running and classifying
# ----------------------------------------------------------------------------
def run(cmd, timeout, env):
    t0 = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                         start_new_session=True)
    try:
        _, err = p.communicate(timeout=timeout)
        return p.returncode, err, time.time() - t0
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        _, err = p.communicate()
        return None, err, time.time() - t0


def output_problems(folder):
    """NUL bytes or non-finite numbers in the files a successful run wrote."""
    problems = []
    if not os.path.isdir(folder):
        return problems
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if not os.path.isfile(path):
            continue
        with open(path, 'rb') as f:
            data = f.read()
        if name.endswith('.bin'):
            n = len(data) // 8
            bad = sum(1 for (v,) in struct.iter_unpack('<d', data[:8 * n]) if not math.isfinite(v))
            if bad:
                problems.append('%s: %d non-finite float64' % (name, bad))
            continue
        if b'\0' in data:
            problems.append('%s: %d NUL bytes' % (name, data.count(b'\0')))
        if data.startswith(TRUTH_HEADER):
            # rpy_imu and p_imu_n are NaN by definition when the source has
            # no IMU pose (a reference converted from GNSS, docs/formats.md).
            data = b'\n'.join(strip_truth_imu_columns(l) for l in data.split(b'\n'))
        m = NON_FINITE.search(data)
        if m:
            line = data.count(b'\n', 0, m.start()) + 1
            problems.append('%s: non-finite "%s" on line %d' % (name, m.group(0).decode(), line))
    return problems


TRUTH_HEADER = b'# wheelins-truth v1'
TRUTH_IMU_COLUMNS = range(10, 16)  # rpy_imu (3), p_imu_n (3) of the 17 columns


def strip_truth_imu_columns(line):
    if line.startswith(b'#'):
        return line
    fields = line.split()
    if len(fields) == 17 and all(NON_FINITE.fullmatch(fields[i]) for i in TRUTH_IMU_COLUMNS):
        return b' '.join(f for i, f in enumerate(fields) if i not in TRUTH_IMU_COLUMNS)
    return line


def classify(rc, err, out_dir):
    if rc is None:
        return 'hang', 'timeout'
    if rc < 0 or SANITIZER.search(err):
        m = SANITIZER.search(err)
        return 'crash', ('signal %d' % -rc if rc < 0 else '') + (
            ' ' + m.group(0).decode() if m else '')
    if rc != 0:
        return ('error' if err.strip() else 'crash'), 'exit %d' % rc
    problems = output_problems(out_dir)
    if problems:
        return 'garbage', '; '.join(problems[:3])
    return 'success', ''


# ----------------------------------------------------------------------------
# the two programs
# ----------------------------------------------------------------------------
class RunTarget:
    name = 'wheelins_run'

    def __init__(self, args):
        src = os.path.join(REPO, 'data', 'generated', 'smoke')
        with open(os.path.join(src, 'wheel_imu.bin'), 'rb') as f:
            self.imu = f.read()[:args.imu_records * RECORD]
        t_end, = struct.unpack_from('<d', self.imu, len(self.imu) - RECORD)
        with open(os.path.join(src, 'wheel_imu.yaml')) as f:
            self.config = f.read()
        with open(os.path.join(src, 'truth.txt')) as f:
            truth = []
            for line in f:
                if not line.startswith('#') and float(line.split()[0]) > t_end + 1.0:
                    break
                truth.append(line)
        self.truth = ''.join(truth)
        self.exe = os.path.join(args.run_build or args.build, 'apps', 'wheelins_run')

    def prepare(self, work, rng):
        imu, config, truth = self.imu, self.config, self.truth
        notes = []
        for _ in range(rng.choice([1, 1, 2, 3])):
            what = rng.random()
            if what < 0.5:
                imu, note = mutate_imu(imu, rng)
            elif what < 0.8:
                config, note = mutate_lines(config, rng, YAML_VALUES, 'config')
            elif what < 0.9:
                config, note = mutate_config_path(config, rng, work)
            else:
                truth, note = mutate_lines(truth, rng, ['1e300', 'nan', '-1', 'x', ''], 'truth', ' ')
            notes.append(note)
        write(work, 'wheel_imu.bin', imu)
        write(work, 'config.yaml', config)
        write(work, 'truth.txt', truth)
        out = os.path.join(work, 'out')
        return [self.exe, '--config', os.path.join(work, 'config.yaml'), '--output', out], out, notes


class ImportTarget:
    name = 'wheelins_import_wid'

    def __init__(self, args):
        self.bases = []
        if args.wid_trial and os.path.isdir(args.wid_trial):
            self.bases.append({n: read_text(os.path.join(args.wid_trial, n))
                               for n in ('GNSS.csv', 'IMU2.csv', 'CAR.csv')})
        sample = os.path.join(REPO, 'tests', 'data', 'wid_sample')
        self.bases.append({'GNSS.csv': read_text(os.path.join(sample, 'GNSS.csv')),
                           'IMU2.csv': read_text(os.path.join(sample, 'IMU_bad.csv'))})
        self.exe = os.path.join(args.import_build or args.build, 'apps', 'wheelins_import_wid')

    def prepare(self, work, rng):
        base = self.bases[0] if len(self.bases) == 1 or rng.random() < 0.85 else self.bases[1]
        files = dict(base)
        body = 'CAR.csv' in files and rng.random() < 0.2
        notes = []
        for _ in range(rng.choice([1, 1, 2, 3])):
            name = rng.choice(['GNSS.csv', 'IMU2.csv'] + (['CAR.csv'] if body else []))
            if rng.random() < 0.15 and name != 'GNSS.csv':
                files[name], note = mutate_csv_clock(files[name], rng)
            else:
                files[name], note = mutate_lines(files[name], rng, CSV_VALUES, name, ',')
            notes.append(note)
        for name, text in files.items():
            if name != 'CAR.csv' or body:
                write(work, name, text)
        out = os.path.join(work, 'out')
        cmd = [self.exe, '--trial', work, '--output', out]
        cmd += ['--imu', 'CAR', '--odometer_imu', 'IMU2'] if body else ['--imu', 'IMU2']
        return cmd, out, notes


def read_text(path):
    with open(path, encoding='latin-1') as f:
        return f.read()


def write(folder, name, data):
    mode = 'wb' if isinstance(data, bytes) else 'w'
    kw = {} if isinstance(data, bytes) else {'encoding': 'latin-1'}
    with open(os.path.join(folder, name), mode, **kw) as f:
        f.write(data)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--build', default=os.path.join(REPO, 'build', 'asan'),
                    help='build folder with apps/ (default build/asan, the sanitizer build)')
    ap.add_argument('--run_build', default='',
                    help='build folder of wheelins_run if not --build')
    ap.add_argument('--import_build', default='',
                    help='build folder of wheelins_import_wid if not --build')
    ap.add_argument('--minutes', type=float, default=10.0, help='how long to fuzz')
    ap.add_argument('--runs', type=int, default=0, help='stop after this many runs (0: no limit)')
    ap.add_argument('--timeout', type=float, default=60.0, help='a run longer than this is a hang [s]')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--out', default='/tmp/wheelins_fuzz_apps', help='work folder (emptied)')
    ap.add_argument('--imu_records', type=int, default=4000, help='smoke IMU records used (200 Hz)')
    ap.add_argument('--wid_trial', default=os.path.join(os.path.dirname(REPO), 'shared', 'data',
                                                         'wid', 'trial02'))
    ap.add_argument('--import_share', type=float, default=0.3,
                    help='share of the runs that fuzz wheelins_import_wid')
    args = ap.parse_args()

    rng = random.Random(args.seed)
    shutil.rmtree(args.out, ignore_errors=True)
    os.makedirs(os.path.join(args.out, 'cases'))
    targets = {'run': RunTarget(args), 'import': ImportTarget(args)}
    env = dict(os.environ)
    env.setdefault('ASAN_OPTIONS', 'halt_on_error=1:detect_leaks=1')
    env.setdefault('UBSAN_OPTIONS', 'halt_on_error=1:print_stacktrace=1')
    classes = ['crash', 'hang', 'garbage', 'error', 'success']
    counts = {t.name: {c: 0 for c in classes} for t in targets.values()}
    saved = {c: 0 for c in classes}
    deadline = time.time() + 60.0 * args.minutes
    n = 0
    work = os.path.join(args.out, 'work')
    while time.time() < deadline and (args.runs == 0 or n < args.runs):
        n += 1
        target = targets['import' if rng.random() < args.import_share else 'run']
        shutil.rmtree(work, ignore_errors=True)
        os.makedirs(work)
        cmd, out_dir, notes = target.prepare(work, rng)
        rc, err, seconds = run(cmd, args.timeout, env)
        cls, why = classify(rc, err, out_dir)
        counts[target.name][cls] += 1
        if cls in ('crash', 'hang', 'garbage'):
            print('run %d %s: %s (%s) after %.1f s; %s' % (n, target.name, cls, why.strip(), seconds,
                                                           ' | '.join(notes)), flush=True)
            if saved[cls] < MAX_SAVED:
                saved[cls] += 1
                case = os.path.join(args.out, 'cases', '%s-%04d' % (cls, n))
                shutil.rmtree(os.path.join(work, 'out'), ignore_errors=True)
                shutil.copytree(work, case)
                with open(os.path.join(case, 'cmd.txt'), 'w') as f:
                    f.write(' '.join(cmd).replace(work, case) + '\n' + '\n'.join(notes) + '\n' +
                            cls + ': ' + why + '\n')
                with open(os.path.join(case, 'stderr.txt'), 'wb') as f:
                    f.write(err)
    shutil.rmtree(work, ignore_errors=True)
    summary = {'runs': n, 'minutes': args.minutes, 'seed': args.seed,
               'programs': [t.exe for t in targets.values()],
               'counts': counts}
    with open(os.path.join(args.out, 'summary.json'), 'w') as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary, indent=1))
    bad = sum(c[k] for c in counts.values() for k in ('crash', 'hang', 'garbage'))
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
