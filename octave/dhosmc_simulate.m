function R = dhosmc_simulate (file, overrides)
  % R = dhosmc_simulate (file [, overrides]): simulates every controller of a scenario file
  % (TOML, see examples/README.md) like `dhosmc simulate`. overrides is a cell array of
  % 'key=value' strings (the CLI's --set). R has fields order, seed, step, duration, every,
  % table and controllers, a struct array with fields name, kind, t (N-by-1), x, y (N-by-n), u,
  % d, V, Psi, xhat (N-by-n: the observer's estimate; [] without an observer) and metrics (the
  % entries of metrics.json). The samples are those of the CLI's CSV files: every [output]
  % every-th (set it with the override 'output.every=k'). A diverged loop gives the warning
  % dhosmc:NumericalError; bad input the error dhosmc:InputError.
  if nargin < 2
    R = dhosmc_mex ('simulate', file);
  else
    R = dhosmc_mex ('simulate', file, overrides);
  end
end
