% Helpers of the Octave tests (test_dhosmc.m, test_dhosmc_controller.m source this file).
1;

function check (cond, what)
  if ! cond
    error ('dhosmc_test:failed', 'FAILED: %s', what);
  end
  printf ('ok   %s\n', what);
end

function msg = error_of (f)
  msg = '';
  try
    f ();
  catch err
    msg = [err.identifier ' ' err.message];
  end
end

% The cases of the controller table (dhosmc_mex ('controller_parameter_cases')) that run (c, p)
% does not accept or refuse as the table says, one line each; p is the case's parameters with
% Octave's design value (a struct of dhosmc_design_*) for a file name, and run returns the error
% message (error_of). A refusal must carry the case's message, and with input_error be a
% dhosmc:InputError.
function failed = table_case_failures (C, run, input_error)
  D2 = dhosmc_design_homogeneous (2, 2);
  failed = {};
  for i = 1:numel (C)
    c = C(i);
    p = c.params;
    if isfield (p, 'design') && ischar (p.design)
      p.design = D2;
    end
    msg = run (c, p);
    if isempty (c.error)
      ok = isempty (msg);
    else
      ok = (! input_error || strncmp (msg, 'dhosmc:InputError', 17)) && ...
           ! isempty (strfind (msg, c.error));
    end
    if ! ok
      failed{end + 1} = sprintf ('%s: expected "%s", got "%s"', c.name, c.error, msg);
    end
  end
  if ! isempty (failed)
    printf ('%s\n', failed{:});
  end
end

% dhosmc_simulate's R of a scenario with the --set arguments sets against the CLI's outputs of
% the same run. layout ({field, CSV columns, comparison} rows) says how each controller's CSV
% file holds R's fields; an empty field has no columns, so a file has as many columns as the last
% nonempty field names. mat_ok (S) judges the --format mat file (skipped without libmatio). what:
% the messages of the three checks (the CLI ran, the CSV files, the MAT file).
function cli_outputs_match (cli, scenario, sets, R, layout, mat_ok, what)
  out = tempname ();
  opts = sprintf (' --set %s', sets{:});
  [st, ~] = system (sprintf ('"%s" simulate "%s" --out "%s" --no-figures --quiet%s', cli, ...
                             scenario, out, opts));
  check (st == 0, what{1});
  same = true;
  for i = 1:numel (R.controllers)
    c = R.controllers(i);
    data = dlmread (fullfile (out, [c.name '.csv']), ',', 1, 0);
    last = 0;
    same = same && rows (data) == numel (c.t);
    for k = 1:rows (layout)
      [field, cols, equal] = layout{k, :};
      if ! isempty (c.(field))
        same = same && equal (c.(field), data(:, cols));
        last = max (last, cols(end));
      end
    end
    same = same && columns (data) == last;
  end
  check (same, what{2});
  [st, ~] = system (sprintf ('"%s" simulate "%s" --out "%s/mat" --format mat --quiet%s', cli, ...
                             scenario, out, opts));
  if st == 0
    check (mat_ok (load (fullfile (out, 'mat', 'simulation.mat'))), what{3});
  end
  confirm_recursive_rmdir (false);
  rmdir (out, 's');
end
