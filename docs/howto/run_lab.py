"""
Run your lab on wetclutch
=========================

The instruments drop their files into a folder tree, the *inbox*; ``wetclutch update`` ingests
what is new or changed there, redoes every fit, simulation and report made from it, and nothing
else. Run it from a timer and the store and the reports follow the lab by themselves.

This example builds an inbox from a few of the shipped files (two pairs of one material: the
pin-on-disc sweeps of ``bronze_normal`` in ``lsc_fluid`` and in ``atf``, and the material's
compression test), updates a store from it, drops a new file in, and changes a setting. The
reports are left out to keep it short: ``--reports DIR`` (``reports=``) keeps each pair's report
and the comparison page current the same way.
"""

import shutil
import tempfile
from pathlib import Path

from wetclutch.cli import main
from wetclutch.wcdata import Store
from wetclutch.workflows import DATASETS, update

# lays the shipped files out as an inbox (a lab's instruments would have written it)
from wetclutch.workflows._shipped_inbox import shipped_inbox

FIRST = {"pod_bronze_normal_lsc_fluid_4MPa.csv", "pod_bronze_normal_lsc_fluid_6MPa.csv",
         "pod_bronze_normal_atf_4MPa.txt", "pod_bronze_normal_atf_6MPa.txt",
         "compression_bronze_normal.csv"}
NEW = "pod_bronze_normal_lsc_fluid_8MPa.csv"   # the file the rig writes later

work = Path(tempfile.mkdtemp())
inbox, store = work / "inbox", work / "store"
shipped_inbox(inbox, keep=lambda entry: Path(entry["path"]).name in FIRST)


def show(summary) -> None:
    print("\n".join(summary.lines()))


# %%
# The inbox and its ``wetclutch.toml`` files
# ------------------------------------------
# A ``wetclutch.toml`` in a folder says what the files below it are: ``kind``, ``material`` and
# ``fluid`` are required for each file, the rest (``format``, a reader ``profile``, ``[attrs]``,
# ``[units]``, ``[map]``, ``[const]``, ``ignore``) as ``wetclutch ingest`` takes them. A
# subfolder's file adds to its parent's and overrides it key by key, so the tree says each thing
# once: the material at the top, the fluid below it, the kind in the leaf.
for path in sorted(inbox.rglob("*")):
    depth = len(path.relative_to(inbox).parts) - 1
    print("    " * depth + path.name + ("/" if path.is_dir() else ""))

# %%
# ``[[files]]`` entries apply to the files matching their pattern (the last match wins). The
# rig that writes the 8 MPa series does not log its load set point; the leaf says it for those
# files only.
leaf = inbox / "bronze_normal" / "lsc_fluid" / "pin_on_disc"
with open(leaf / "wetclutch.toml", "a") as f:
    f.write('\n[[files]]               # the 8 MPa series: its set point, not in the file\n'
            'pattern = "*_8MPa.csv"\n[files.attrs]\nnormal_load_setpoint = "56.5 N"\n')
for toml in (inbox / "bronze_normal", inbox / "bronze_normal" / "lsc_fluid", leaf):
    print(f"--- {(toml / 'wetclutch.toml').relative_to(inbox)}")
    print((toml / "wetclutch.toml").read_text())

# %%
# The first update
# ----------------
# Everything is new: the files are ingested, then the material's fits (the modulus from the
# compression test), the pairs' fits (Eq. 7.1 per pressure and pooled, the Eq. A.13 matrix) and
# the pairs' simulations (none here: no rig traces) are made. ``wetclutch update --store STORE
# --inbox INBOX`` does the same from the command line, with ``--workers N`` for the
# independent products.
first = update(store, inbox=inbox, quiet=True)
show(first)

# %%
# Run again with nothing new, and it does nothing, in a fraction of a second: a file whose size,
# time and settings are those it had is not even read.
idle = update(store, inbox=inbox, quiet=True)
show(idle)

# %%
# A new file
# ----------
# The rig drops the 8 MPa sweeps into the pair's folder. ``--dry-run`` says what an update would
# do, and changes nothing. ``wetclutch catalog --stale`` looks at the store alone: it does not
# know the file yet, so nothing there is stale (it lists what a store holds but has not made, a
# fit after ``wetclutch ingest`` by hand, or the products of a newer algorithm version).
shutil.copyfile(DATASETS / "raw" / NEW, leaf / NEW)
main(["update", "--store", str(store), "--inbox", str(inbox), "--dry-run", "--quiet"])
main(["catalog", "--store", str(store), "--stale"])

# %%
# The update ingests the file (with the set point its ``[[files]]`` entry gives) and redoes
# the fits and simulations of that pair only; the ``atf`` pair and the material's modulus are
# not touched.
second = update(store, inbox=inbox, quiet=True)
show(second)

# %%
# The fits are stored under ids made from what they were fitted on, and each knows its inputs:
# ``catalog --lineage`` shows the tree, from the new pooled fit down to the lab files.
db = Store(store)
pooled = [r for r in db.records(kind="friction_surface", material="bronze_normal",
                                fluid="lsc_fluid") if r.conditions.get("pressure") == "pooled"][-1]
main(["catalog", "--store", str(store), "--lineage", pooled.id])

# %%
# A changed setting
# -----------------
# A setting is an input too. The lab finds the compression specimen was 0.62 mm thick, not the
# 0.60 mm its file states, and says so in the compression folder's ``wetclutch.toml``. The file
# is ingested again with the corrected thickness (the new dataset supersedes the old, which
# stays in the store marked so), the modulus is fitted again, and the simulations of both
# pairs, which read the material's datasets, are redone; the friction fits are not.
compression = inbox / "bronze_normal" / "none" / "compression" / "wetclutch.toml"
compression.write_text(compression.read_text() + '\n[attrs]\nspecimen_thickness = "0.62 mm"\n')
third = update(store, inbox=inbox, quiet=True)
show(third)

# %%
# Running it by itself
# --------------------
# ``wetclutch update`` takes a lock on the store (a second one started meanwhile exits, saying
# so), keeps what it made and from which inputs in ``STORE/update.json``, and writes a report
# whole or not at all, so it can run unattended. From cron, every ten minutes (the command from
# the environment wetclutch is installed in)::
#
#     */10 * * * *  cd /lab && wetclutch update --store store --inbox inbox --reports reports
#
# or as a systemd timer (``OnCalendar=*:0/10`` in ``wetclutch-update.timer``, the command in
# the ``ExecStart=`` of its service), or as a watch loop in a terminal::
#
#     cd /lab
#     while true; do
#         wetclutch update --store store --inbox inbox --reports reports --quiet
#         sleep 60
#     done
#
# It exits 2 when a file was refused or a product failed (both are listed in its summary, the
# rest goes on); a refused file is tried again once it (or its ``wetclutch.toml``) changes, a
# failed product once its inputs do.
#
# What it redoes, and why: each product has a *key*, the hash of its inputs' ids and sha256,
# its settings and its algorithm's version, and is redone when its key is not the one it was
# made from:
#
# ==========================  ==========================================================
# product                     made from (the store's current datasets)
# ==========================  ==========================================================
# roughness, flow factors     the material's topographies
# permeability                the material's permeability logs and topographies
# modulus                     the material's compression tests
# friction (Eq. 7.1 fits)     the pair's pin-on-disc sweeps
# matrix (Eq. A.13)           the pair's pin-on-disc sweeps
# drag                        the pair's drag curves
# simulations                 every dataset of the pair and its material (fits included)
# report                      the same, and the report's version and plugins
# comparison page             every report
# ==========================  ==========================================================
#
# So a new pin-on-disc file redoes its pair's fits, simulations and report and the comparison
# page; a new topography redoes the material's roughness, flow factors and permeability and
# every pair of that material downstream; a new wetclutch release whose report changed redoes
# the reports only.
