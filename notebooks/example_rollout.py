# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Runner example: a random policy on a toy env
#
# This notebook is not a paper. It exists so that the workbook's whole path — papermill,
# a results folder written atomically, `run.json`, the headline metric in the summary — is
# exercised end to end until the paper notebooks replace it.

# %% tags=["parameters"]
profile = "quick"  # budget profile: smoke | quick | paper (budgets only, never the task)
seeds = None  # seeds, e.g. [0, 1, 2]; None takes the profile's default
overrides = {}  # config overrides by field name, e.g. {"episodes": 10}
out_dir = "../results/example_rollout/quick"  # where tables, figures and metrics.json go

# %% [markdown]
# ## Setup

# %%
import matplotlib.pyplot as plt

from roughnav import papers
from roughnav.evaluation import interval_estimate, paper_vs_ours
from roughnav.papers.example_rollout import rollout
from roughnav.plotting import save_figure, use_style
from roughnav.results import save_table, write_metrics

use_style()
paper = papers.get("example_rollout")
config = papers.resolve("example_rollout", profile, seeds, overrides)
facts = paper.facts()
config

# %% [markdown]
# ## Roll out

# %%
episodes = rollout(config)
per_seed = episodes.groupby("seed")["return"].mean()
estimate = interval_estimate(per_seed.to_numpy(), metric="mean")
print(f"mean return over {len(per_seed)} seed(s): {estimate}")

# %%
fig, ax = plt.subplots()
ax.hist(episodes["return"], bins=30)
ax.set(xlabel="episode return", ylabel="episodes", title=f"Random policy on {config.env_id}")
save_figure(fig, out_dir, "returns_histogram")

# %% [markdown]
# ## Reported vs. ours

# %%
reported = facts["reported"]["mean_return"]["value"]
comparison = paper_vs_ours(
    [("mean return", reported, estimate)], tolerance=0.25, source="papers/example_rollout.yaml"
)
save_table(comparison, out_dir, "reported_vs_ours")
write_metrics(
    out_dir,
    {"mean_return": estimate.value, "episodes": len(episodes)},
    headline="mean_return",
    ci=(estimate.low, estimate.high),
)
comparison
