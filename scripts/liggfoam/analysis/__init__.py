"""What a finished run means: post-processing, pictures, the report, comparing runs, the verification checks.
May import liggfoam.base, .models, .coupling and .runs."""
