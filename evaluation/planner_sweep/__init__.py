"""The paper's planner experiment (§4.1.2, Figure 5 and Table 3) with the planner alone:
missions x start configurations x preferences x perturbations x modes, each run a plan, a
perturbation where it bites and a re-plan. Mission choice, the run space, one run, the result
file (resumable), the executors and the aggregation into the paper's tables live apart."""
