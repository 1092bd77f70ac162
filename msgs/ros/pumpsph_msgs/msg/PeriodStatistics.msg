# Statistics of one signal over a period of solver steps. Each step enters with the length of
# its time step as its weight, so the mean is the signal's time average over the period.
# NaN when no step of the period had a value (e.g. the sample at t = 0, or a dry section).

float64 mean     # time-weighted mean
float64 stddev   # time-weighted population standard deviation about the mean
float64 min      # smallest step value in the period
float64 max      # largest step value in the period
