"""Running a scenario: the runner and the goals watch."""
