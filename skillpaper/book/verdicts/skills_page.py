"""The tables and numbers of the Skills and options chapter, computed from prepared trials
(:func:`skillpaper.prepare_trial`; the chapter only draws and glues them).

The skills of the first :func:`study_trials` trials are also the ones the invariant-feature
chapter studies; that chapter quotes this chapter's ``n_trials``."""

from __future__ import annotations

import numpy as np
import pandas as pd

from skillpaper.book.figures import action_string
from skillpaper.engine.skills import optimal_action_share

__all__ = ["STUDY_TRIALS", "WALL_PATHS", "study_trials", "trial_skill_table",
           "trial_skill_numbers", "skill_arrays", "skill_numbers", "common_sequences",
           "option_numbers"]  # fmt: skip

#: The most trials whose skills the two chapters study (fewer at a smaller scale).
STUDY_TRIALS = 30
#: The two wall-hugging shortest paths of a 5 × 5 acquisition room.
WALL_PATHS = ("→→→→↑↑↑↑", "↑↑↑↑→→→→")


def study_trials(scale) -> int:
    """The number of trials whose skills the chapters study: ``min(STUDY_TRIALS, trials)``."""
    return min(STUDY_TRIALS, scale.trials)


def trial_skill_table(trial) -> pd.DataFrame:
    """One row per skill of ``trial``: its actions A_Λ (arrows), T_Λ, M_Λ, acquisition
    episodes and the obstacles of its acquisition room."""
    return pd.DataFrame(
        {
            "skill": k + 1,
            "actions A_Λ": action_string(sk.actions),
            "T_Λ": sk.length,
            "M_Λ": sk.M,
            "acquisition episodes": sk.episodes,
            "acquisition-room obstacles": " ".join(f"({x},{y})" for x, y in sk.room.obstacles),
        }
        for k, sk in enumerate(trial.skills)
    )


def trial_skill_numbers(trial) -> dict:
    """The smallest and largest M_Λ of ``trial``'s skills."""
    m = np.array([sk.M for sk in trial.skills])
    return {"t0_M_lo": float(m.min()), "t0_M_hi": float(m.max())}


def skill_arrays(trials) -> tuple[np.ndarray, np.ndarray]:
    """M_Λ and T_Λ of every skill, as arrays [trial, skill]."""
    m = np.array([[sk.M for sk in tr.skills] for tr in trials])
    t = np.array([[sk.length for sk in tr.skills] for tr in trials])
    return m, t


def _sequences(trials) -> pd.Series:
    return pd.Series([action_string(sk.actions) for tr in trials for sk in tr.skills])


def skill_numbers(trials) -> dict:
    """The numbers of the chapter's prose about the skills of ``trials``: their count, M_Λ's
    median, range and quartiles, the share (%) of skills of the shortest length 8 and the
    longest length, the share (%) of wall-hugging paths (:data:`WALL_PATHS`), the distinct
    action sequences, and the median and largest acquisition episodes."""
    m, t = skill_arrays(trials)
    episodes = np.array([sk.episodes for tr in trials for sk in tr.skills])
    seqs = _sequences(trials)
    return {
        "n_skills": int(m.size),
        "M_median": float(np.median(m)),
        "M_lo": float(m.min()),
        "M_hi": float(m.max()),
        "M_iqr_lo": float(np.quantile(m, 0.25)),
        "M_iqr_hi": float(np.quantile(m, 0.75)),
        "share_T8": 100 * float((t == 8).mean()),
        "T_max": int(t.max()),
        "share_wall": 100 * float(seqs.isin(list(WALL_PATHS)).mean()),
        "n_distinct": int(seqs.nunique()),
        "ep_median": float(np.median(episodes)),
        "ep_max": int(episodes.max()),
    }


def common_sequences(trials, top: int = 8) -> pd.DataFrame:
    """The ``top`` most common action sequences of the skills, with their counts."""
    common = _sequences(trials).value_counts().head(top)
    return common.rename("skills").rename_axis("action sequence A_Λ").reset_index()


def _shares(trials) -> np.ndarray:
    return np.array(
        [optimal_action_share(sk.policy, sk.room) for tr in trials for sk in tr.option_sources]
    )


def option_numbers(trial, trials, early) -> dict:
    """The numbers of the chapter's prose about the options: ``trial``'s option count and the
    share (%) of its options' moves that collide; over ``trials`` the option sources' mean
    acquisition episodes, the share (%) of acquisition rooms rejected and the share (%) of
    optimal actions (mean, smallest, share of policies optimal everywhere); the same for
    ``early``, the trials prepared with the earlier stopping rule."""
    opts, room = trial.options, trial.room
    moves = [
        room.step(s, int(opts.action[k, s]))[1]
        for k in range(opts.n_policies)
        for s in range(room.blocked.size)
        if not room.blocked[s] and not opts.local_goal[s]
    ]
    sources = [sk for tr in trials for sk in tr.option_sources]
    early_sources = [sk for tr in early for sk in tr.option_sources]
    shares, early_shares = _shares(trials), _shares(early)
    return {
        "n_options": opts.n_options,
        "acq_eps_optimal": float(np.mean([sk.episodes for sk in sources])),
        "acq_eps_early": float(np.mean([sk.episodes for sk in early_sources])),
        "acq_rejected": 100 * (1 - len(sources) / sum(sk.rooms for sk in sources)),
        "early_share_mean": 100 * float(early_shares.mean()),
        "early_share_min": 100 * float(early_shares.min()),
        "early_share_all": 100 * float((early_shares == 1).mean()),
        "opt_collide": 100 * float(np.mean(moves)),
        "opt_share_mean": 100 * float(shares.mean()),
        "opt_share_all": 100 * float((shares == 1).mean()),
        "opt_share_min": 100 * float(shares.min()),
    }
