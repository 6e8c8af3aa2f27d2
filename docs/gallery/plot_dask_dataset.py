"""
Evaluating a dataset on a local Dask cluster
============================================

With the ``distributed`` extra (Dask and pyarrow), a dataset is a directory of Parquet chunks
and every chunk is one Dask task. ``sample_dataset`` writes the paper's ``D(r)`` chunk by chunk
(chunk ``c`` drawn from the seed sequence ``(seed, c)``, so any process draws the same grasps);
``evaluate_dataset`` runs the batch pipeline on every chunk, one task each, on any
``distributed.Client``, and writes one result file per chunk. A re-run skips the chunks already
written, and the values equal those of ``evaluate`` in one process, bit for bit.

Here the cluster is a small ``LocalCluster`` in this process (``processes=False``); on a real
cluster replace it by ``Client("tcp://HOST:8786")``, with the dataset on a shared path.
"""

# %%
# A dataset of D(2) in chunks
# ---------------------------
import shutil
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pyarrow.parquet as pq
from dask.distributed import Client, LocalCluster

from graspq_verify import evaluate, evaluate_dataset
from graspq_verify.dataset import load_dataset, open_dataset, sample_dataset

work = Path(tempfile.mkdtemp(prefix="graspq-gallery-"))
data = sample_dataset(work / "d2", n=600, m=3, r=2.0, mu=1.0, seed=0, chunk=150)
print(f"{data.n} grasps of {data.m} contacts in {data.chunks} chunks of {data.chunk}")
print("files:", sorted(p.name for p in (work / "d2").iterdir()))

# %%
# One task per chunk
# ------------------
# Each task runs the pipeline on its chunk with one thread, writes
# ``part-XXXXX.parquet`` (``index``, ``Q_lower``, ``decided_by``) and returns only counts.
cluster = LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None)
client = Client(cluster)
summary = evaluate_dataset(work / "d2", edges=8, client=client, out=work / "results")
print(f"computed {summary.computed} chunks, skipped {summary.skipped}, stable {summary.stable}")
print("decided by:", summary.counts)

again = evaluate_dataset(work / "d2", edges=8, client=client, out=work / "results")
print(f"re-run: computed {again.computed}, skipped {again.skipped}")

# %%
# The results as one table
# ------------------------
# Parquet readers skip the manifests (``_dataset.json``, ``_results.json``), so the directory
# reads as one table. The values equal a plain ``evaluate`` of the whole dataset.
table = pq.read_table(work / "results")
order = np.argsort(table.column("index").to_numpy())
q = table.column("Q_lower").to_numpy()[order]
decided_by = np.asarray(table.column("decided_by").to_pylist())[order]
plain = evaluate(load_dataset(open_dataset(work / "d2")), edges=8)
print(
    f"{table.num_rows} rows; equal to evaluate() in one process: {np.array_equal(q, plain.values)}"
)
client.close()
cluster.close()
shutil.rmtree(work)  # the example's dataset and results were temporary

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
ax1.hist(q[q > 0], bins=30, color="tab:blue")
ax1.set_xlabel("Q_8^- of the force-closure grasps")
ax1.set_ylabel("grasps")
ax1.set_title(f"D(2): {np.mean(q > 0):.1%} of {len(q)} grasps force closure")
stages, counts = np.unique(decided_by, return_counts=True)
ax2.barh(stages, counts, color="tab:gray")
ax2.set_xlabel("grasps")
ax2.set_title("the pipeline stage that decided each grasp")
fig.tight_layout()
plt.show()
