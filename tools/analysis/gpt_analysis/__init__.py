"""Analysis tools for gptd recordings: gpt-analyze and gpt-calibrate.

Written with Debian's numpy, scipy, pandas and matplotlib; the recording
columns they use are listed once, in gpt_analysis.schema."""
