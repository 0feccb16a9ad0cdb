"""The report and the plot data: the paper's numbers beside ours with their verdicts, the summary,
the metrics file and the tables behind ``dvc plots``, all read from the stages' outputs (theory
curves included: the stage that computes one writes it); nothing of the physics is computed here."""
