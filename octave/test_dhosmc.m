% Tests of the MEX gateway (run by CTest: octave-cli --path build/octave test_dhosmc.m).
src = getenv ('DHOSMC_SOURCE_DIR');
source (fullfile (src, 'octave', 'test_util.m'));  % check, error_of, table_case_failures, …
paper = fullfile (src, 'examples', 'paper.toml');

% Designs (reference gains: docs/paper-facts.md §1).
D = dhosmc_design_homogeneous (3, 2);
check (strcmp (D.kind, 'homogeneous') && D.n == 3 && D.rho == 2, 'design_homogeneous fields');
check (max (abs (D.K - [-310.4, -91.7333, -12])) < 1e-3, 'design_homogeneous: the paper''s K');
check (norm (D.P * D.X - eye (3)) < 1e-9, 'P = inv(X)');
D4 = dhosmc_design_homogeneous (4, 2);
check (abs (D4.K(1) / -7680.4849 - 1) < 1e-7, 'design_homogeneous n = 4');
L = dhosmc_design_lmi (3, 1, 0.5, 1);
check (strcmp (L.kind, 'lmi') && strcmp (L.objective, 'balanced') && L.margins.X > 0, ...
       'design_lmi fields');
check (norm (L.K - L.Y / L.X) < 1e-8 * norm (L.K), 'design_lmi: K = Y inv(X)');

% Norm (reference values: docs/paper-facts.md §7).
V = dhosmc_norm (D.P, [1 0 0]);
check (abs (V - 1.97971947408) < 1e-10, 'norm of (1, 0, 0)');
Y = [1 0 0; 0 0 1; 0.3 -0.2 0.5];
v = dhosmc_norm (D.P, Y);
check (isequal (size (v), [3 1]) && abs (v(2) - 0.17385827634) < 1e-10, 'norm of rows');
lam = 1.7;
check (max (abs (dhosmc_norm (D.P, Y * diag ([lam^3 lam^2 lam])) - lam * v)) < 1e-12, ...
       'norm is homogeneous');

% Simulate the paper's scenario.
R = dhosmc_simulate (paper);
check (R.order == 3 && numel (R.controllers) == 2, 'simulate: two controllers');
c = R.controllers(1);
check (strcmp (c.name, 'delayed') && isequal (size (c.x), [2001 3]) && ...
       isequal (size (c.u), [2001 1]), 'simulate: array shapes');
check (all (isfinite (c.u)) && c.metrics.final_norm < 0.5, 'simulate: the delayed HOSMC converges');
R2 = dhosmc_simulate (paper, {'simulation.duration=1', 'controller.hosmc.v_min=0.2'});
check (numel (R2.controllers(2).t) == 201, 'simulate: overrides');
check (isequal (R2.controllers(1).u, c.u(1:201)), 'simulate: same realization');

% Errors carry the CLI's messages.
m = error_of (@() dhosmc_simulate (paper, {'controller.delayed.chi=1.0'}));
check (strncmp (m, 'dhosmc:InputError', 17) && ! isempty (strfind (m, 'chi must be > 1')), ...
       'simulate: InputError');
m = error_of (@() dhosmc_design_homogeneous (3, -1));
check (strncmp (m, 'dhosmc:InputError', 17), 'design: InputError');
m = error_of (@() dhosmc_norm ([1 2; 3 1], [1 1]));
check (strncmp (m, 'dhosmc:InputError', 17), 'norm: bad P');
% Numbers are range-checked where they are read: no wrapping of n, no inf reaching a design.
m = error_of (@() dhosmc_design_homogeneous (2^32 + 3, 2));
check (! isempty (strfind (m, 'n must be an integer >= 1 and <= 20')), 'design: n = 2^32 + 3');
m = error_of (@() dhosmc_design_homogeneous (3, Inf));
check (! isempty (strfind (m, 'rho must be a finite number')), 'design: rho = Inf');
m = error_of (@() dhosmc_simulate (paper, {'controller.delayed.chi=inf'}));
check (! isempty (strfind (m, 'chi must be a finite number of magnitude <= 1e150')), ...
       'simulate: chi = inf');
% Controllers from the table (dhosmc/control/controller_parameters.hpp): the cases generated from
% it are accepted or refused as by the scenario reader and the Python module.
Rc = dhosmc_control ('super-twisting', struct ('c', [1 1], 'k1', 3, 'k2', 5), (0:2)' * 1e-3, ...
                    [1 0; 1 0; 1 0]);
check (isequal (size (Rc.u), [3 1]) && abs (Rc.u(1) + 3) < 1e-12, 'control: super-twisting, k1');
Rc = dhosmc_control ('quasi-continuous', struct ('alpha', 2, 'observer', struct ('kind', 'levant')), ...
                    (0:9)' * 1e-3, repmat ([1 0], 10, 1));
check (numel (Rc.u) == 10 && all (isfinite (Rc.u)), 'control: quasi-continuous with an observer');
m = error_of (@() dhosmc_control ('smc', struct ('c', [1 1], 'chi', 2), 0, [1 0]));
check (! isempty (strfind (m, 'chi does not apply to kind "smc" (its keys: k, c)')), ...
       'control: a key of another kind');
P = dhosmc_mex ('controller_parameters');
check (any (strcmp ({P.key}, 'observer.order')) && any (strcmp ({P.key}, 'alpha')), ...
       'controller_parameters: the table');
C = dhosmc_mex ('controller_parameter_cases');
failed = table_case_failures (C, @(c, p) error_of (@() dhosmc_control (c.kind, p, (0:2)' * c.step, ...
                                                                      repmat ([0.1 0.2], 3, 1))), ...
                              false);
check (isempty (failed) && numel (C) > 100, sprintf ('control: %d table cases', numel (C)));
% simulate --format mat (libmatio) holds the same samples as dhosmc_simulate.
cli = getenv ('DHOSMC_CLI');
if ! isempty (cli)
  out = tempname ();
  [st, txt] = system (sprintf ('"%s" simulate "%s" --out "%s" --format mat --quiet', cli, paper, out));
  if st == 0
    S = load (fullfile (out, 'simulation.mat'));
    check (S.order == 3 && numel (S.controllers) == 2 && ! isfield (S.controllers, 'x_ref'), ...
           '--format mat: variables (no x_ref without a reference)');
    same = true;
    for i = 1:2
      a = S.controllers(i); b = R.controllers(i);
      same = same && strcmp (a.name, b.name) && isequal (a.t, b.t) && isequal (a.x, b.x) ...
             && isequal (a.y, b.y) && isequal (a.u, b.u) && isequal (a.d, b.d) ...
             && isequal (a.V, b.V) && isequal (isnan (a.Psi), isnan (b.Psi)) ...
             && isequal (a.Psi(! isnan (a.Psi)), b.Psi(! isnan (b.Psi)));
    end
    check (same, '--format mat: identical to dhosmc_simulate');
    confirm_recursive_rmdir (false);
    rmdir (out, 's');
  else
    check (! isempty (strfind (txt, 'libmatio')), '--format mat: only fails without libmatio');
  end
end
% [output] every and the observer's estimate xhat are those of the CLI's CSV files (compare.toml:
% "delayed-output" has an observer), and of its --format mat file.
compare = fullfile (src, 'examples', 'compare.toml');
sets = {'simulation.duration=1', 'output.every=3'};
C = dhosmc_simulate (compare, sets);
check (C.every == 3 && numel (C.controllers) == 5 && numel (C.controllers(1).t) == 67, ...
       'simulate: honours [output] every');
o = C.controllers(5);
check (strcmp (o.name, 'delayed-output') && isequal (size (o.xhat), [67 3]) && ...
       isempty (C.controllers(1).xhat) && ! isequal (o.xhat, o.y), 'simulate: xhat');
if ! isempty (cli)
  % isequaln: V and Psi are NaN where a controller has none.
  layout = {'t', 1, @isequal; 'x', 2:4, @isequal; 'y', 5:7, @isequal; 'u', 8, @isequal; ...
            'd', 9, @isequal; 'V', 10, @isequaln; 'Psi', 11, @isequaln; 'xhat', 12:14, @isequaln};
  cli_outputs_match (cli, compare, sets, C, layout, ...
                     @(S) isequal (S.controllers(5).xhat, o.xhat) && ...
                          isempty (S.controllers(1).xhat) && isequal (S.controllers(5).t, o.t), ...
                     {'simulate compare.toml with the CLI', ...
                      'simulate: every and xhat as in the CLI''s CSV files', ...
                      '--format mat: xhat and every as dhosmc_simulate'});
end
% A [reference] (dc_motor.toml): x_ref is the CSV's xref columns, in the struct and the MAT
% file; a scenario without one has no x_ref field. kind = "lqr" is reported as "lqr".
motor = fullfile (src, 'examples', 'dc_motor.toml');
msets = {'simulation.duration=0.2'};
M = dhosmc_simulate (motor, msets);
names = arrayfun (@(c) c.name, M.controllers, 'UniformOutput', false);
kinds = arrayfun (@(c) c.kind, M.controllers, 'UniformOutput', false);
check (isequal (names, {'delayed', 'hosmc', 'super-twisting', 'lqr'}) && ...
       isequal (kinds, {'delayed-hosmc', 'hosmc', 'super-twisting', 'lqr'}), 'simulate: kind lqr');
t = M.controllers(1).t;
check (isfield (M.controllers, 'x_ref') && isequal (size (M.controllers(4).x_ref), [201 2]) && ...
       max (abs (M.controllers(4).x_ref - [0.5 * sin(2 * t), cos(2 * t)])(:)) < 1e-15 && ...
       ! isfield (R.controllers, 'x_ref'), 'simulate: x_ref = (r, r'') only with a reference');
if ! isempty (cli)
  cli_outputs_match (cli, motor, msets, M, {'t', 1, @isequal; 'x', 2:3, @isequal; ...
                                            'x_ref', 10:11, @isequal}, ...
                     @(S) numel (S.controllers) == 4 && ! isfield (S.controllers, 'xhat') && ...
                          isequal ({S.controllers.kind}, {M.controllers.kind}) && ...
                          isequal ({S.controllers.x_ref}, {M.controllers.x_ref}), ...
                     {'simulate dc_motor.toml with the CLI', ...
                      'simulate: x_ref as in the CLI''s CSV files', ...
                      '--format mat: x_ref and kind lqr as dhosmc_simulate'});
end
printf ('all octave tests passed\n');
