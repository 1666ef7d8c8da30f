"""The docs' generated tables (workflow/scripts/doc_tables.py, docs/workflow.md "Doc tables"):
every committed table is what its committed results produce; a changed table
or a broken results file is found, naming the file; every results file is its
manifest's, one ok row per job, with the provenance columns."""
import csv
import os
import re
import shutil
import tempfile
import unittest

from workflow_test_support import ROOT
import doc_tables
import manifest


class DocTables(unittest.TestCase):
    def test_committed_tables_are_what_their_results_produce(self):
        self.assertEqual(doc_tables.update(ROOT, list(doc_tables.TABLES), check=True), [])

    def test_results_are_one_ok_row_per_job_of_the_manifest_with_provenance(self):
        for name, (mpath, _, _) in doc_tables.TABLES.items():
            m = manifest.load(os.path.join(ROOT, mpath), ROOT)
            with open(os.path.join(ROOT, doc_tables.results_path(name)), newline="") as f:
                rows = list(csv.DictReader(f))
            key = ("dataset", "estimator", "variant", "seed")
            self.assertEqual(sorted(tuple(r[k] for k in key) for r in rows),
                             sorted(tuple(j[k] for k in key) for j in manifest.jobs(m)), name)
            for r in rows:
                self.assertEqual(r["status"], "ok", (name, r["log"]))
                self.assertRegex(r["commit"], r"^[0-9a-f]{40}(-dirty)?$")
                self.assertRegex(r["config_sha256"], r"^[0-9a-f]{64}$")
                self.assertGreaterEqual(int(r["cores"]), 1)
                self.assertGreaterEqual(int(r["threads"]), 1)

    def scratch_root(self, d):
        """A repository copy with the docs and results of the tables (config/, data/ linked)."""
        for sub in ("config", "data"):
            os.symlink(os.path.join(ROOT, sub), os.path.join(d, sub))
        os.makedirs(os.path.join(d, doc_tables.RESULTS_DIR))
        for name, (_, doc, _) in doc_tables.TABLES.items():
            os.makedirs(os.path.dirname(os.path.join(d, doc)), exist_ok=True)
            shutil.copy(os.path.join(ROOT, doc), os.path.join(d, doc))
            shutil.copy(os.path.join(ROOT, doc_tables.results_path(name)), os.path.join(d, doc_tables.results_path(name)))

    def test_a_changed_table_is_found_and_rewritten(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_doc_tables_") as d:
            self.scratch_root(d)
            name, (_, doc, _) = next(iter(doc_tables.TABLES.items()))
            path = os.path.join(d, doc)
            with open(path) as f:
                text = f.read()
            begin = text.index(doc_tables.BEGIN % (name, doc_tables.results_path(name)))
            number = re.compile(r"\| (\d+\.\d{3}) \|")
            m = number.search(text, begin)
            changed = text[:m.start(1)] + "%.3f" % (float(m.group(1)) + 1) + text[m.end(1):]
            with open(path, "w") as f:
                f.write(changed)
            problems = doc_tables.update(d, [name], check=True)
            self.assertEqual(len(problems), 1)
            self.assertIn(doc, problems[0])
            self.assertIn("table " + name, problems[0])
            self.assertEqual(doc_tables.update(d, [name], check=False), [])
            with open(path) as f:
                self.assertEqual(f.read(), text)

    def test_a_broken_results_file_names_the_file_the_line_and_the_column(self):
        with tempfile.TemporaryDirectory(prefix="wheelins_doc_tables_") as d:
            path = os.path.join(d, "r.csv")
            with open(path, "w") as f:
                f.write("dataset,estimator\nsmoke,ekf\n")
            with self.assertRaisesRegex(doc_tables.TableError, re.escape(path) + ": line 1: missing columns"):
                doc_tables.read_results(path)
            with open(path, "w") as f:
                f.write(",".join(manifest.RESULT_COLUMNS) + "\n")
                f.write(",".join("x" if c == "final_pct" else "" for c in manifest.RESULT_COLUMNS) + "\n")
            with self.assertRaisesRegex(doc_tables.TableError, re.escape(path) + ": line 2: column final_pct"):
                doc_tables.read_results(path)

    def test_a_doc_without_its_markers_is_an_error_naming_the_doc(self):
        with self.assertRaisesRegex(doc_tables.TableError, "docs/x.md: expected one line"):
            doc_tables.replace_block("no markers here\n", "docs/x.md", "decisions", "| a |")


if __name__ == "__main__":
    unittest.main()
