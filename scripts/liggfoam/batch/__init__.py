"""Many runs of one case: a sweep file's runs on this machine and their table.
May import every stage below it (base, models, coupling, runs, analysis)."""
