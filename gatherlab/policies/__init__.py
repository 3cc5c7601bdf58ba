"""Policies of the adversary within the model: schedulers, stop policies and ASYNC timing models."""
from .movement import STOP_POLICIES, StopPolicy, make_stop_policy, sigma_lambda, stop_policy
from .schedulers import SCHEDULERS, Scheduler, make_scheduler, scheduler
from .timing import ASYNC_MODELS, READS, Timing, TimingModel, timing_model

__all__ = ["STOP_POLICIES", "StopPolicy", "make_stop_policy", "sigma_lambda", "stop_policy",
           "SCHEDULERS", "Scheduler", "make_scheduler", "scheduler",
           "ASYNC_MODELS", "READS", "Timing", "TimingModel", "timing_model"]
