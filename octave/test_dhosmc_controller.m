% Tests of dhosmc_controller, the controller object (run by CTest: octave-cli --path build/octave
% test_dhosmc_controller.m).
1;
% The outputs of c.step over the rows of Y at the times T, as the m-by-3 [u V psi].
function S = run_object (c, T, Y)
  S = zeros (numel (T), 3);
  for k = 1:numel (T)
    [S(k, 1), S(k, 2), S(k, 3)] = c.step (T(k), Y(k, :));
  end
end

function make_and_step (kind, p)
  c = dhosmc_controller (kind, p);
  c.step (0, [0.1 0.2]);
end

% A case of the controller table as an object of its order and step: the error it gives, or ''.
function msg = case_message (c, p)
  p.step = c.step;
  p.n = c.n;
  msg = error_of (@() make_and_step (c.kind, p));
end

function set_property (c, name)
  c.(name) = 2;
end

src = getenv ('DHOSMC_SOURCE_DIR');
source (fullfile (src, 'octave', 'test_util.m'));  % check, error_of, table_case_failures
paper = fullfile (src, 'examples', 'paper.toml');
h = 5e-3;
D = dhosmc_design_homogeneous (3, 2);

% Inputs: the measured y of the paper's closed loop (noise w = 0.1 rand), and a sweep of
% y = D_r(s) z over nine decades of s with a turning direction z (V_y from 1e-6 to 1e3).
R = dhosmc_simulate (paper);
T1 = R.controllers(1).t;
Y1 = R.controllers(1).y;
k = (0:1499)';
s = 10 .^ (-6 + 9 * abs (sin (3 * pi * k / numel (k))));
a = 0.05 * k;
T2 = k * h;
Y2 = [s .^ 3 .* cos(a), s .^ 2 .* sin(a), s .* cos(2 * a)];

% One object per kind and parameter set (params as dhosmc_control takes them, with the step).
lev = struct ('kind', 'levant', 'order', 3, 'L', 2);
% (no space before a call's parenthesis inside braces: it would split the element)
cases = {
  'delayed-hosmc', struct('design', D, 'chi', 1.1, 'eta', 0.1);
  'delayed-hosmc', struct('K', D.K, 'P', D.P, 'chi', 1.3, 'eta', 0.02, 'psi_min', 1e-3, ...
                           'u_max', 50, 'discretization', 'semi-implicit');
  'delayed-hosmc', struct('design', D, 'chi', 1.1, 'eta', 0.1, 'observer', lev);
  'hosmc', struct('design', D, 'v_min', 0.1);
  'hosmc', struct('K', D.K, 'P', D.P, 'v_max', 5, 'u_max', 80, 'norm', 'bisection');
  'linear', struct('K', D.K);
  'smc', struct('k', 2, 'c', [1 2 1]);
  'super-twisting', struct('c', [1 2 1], 'k1', 3, 'k2', 5);
  'quasi-continuous', struct('alpha', 5, 'observer', lev);
};
inputs = {T1, Y1; T2, Y2};
for i = 1:rows (cases)
  kind = cases{i, 1};
  p = cases{i, 2};
  p.step = h;
  po = p;
  po.n = 3;  % the object has no Y to count the columns of
  for j = 1:rows (inputs)
    [T, Y] = inputs{j, :};
    U = dhosmc_control (kind, p, T, Y);
    want = [U.u, U.V, U.psi];
    c = dhosmc_controller (kind, po);
    got = run_object (c, T, Y);
    check (isequaln (got, want) && all (isfinite (want(:, 1))), ...
           sprintf ('%s (case %d, input %d): step = dhosmc_control bit for bit', kind, i, j));
    c.reset ();
    check (isequaln (run_object (c, T, Y), want), ...
           sprintf ('%s (case %d, input %d): reset, then the same outputs', kind, i, j));
    % Part of a run, reset, the whole run: reset clears the window, the warm start, the
    % observer and integrator states.
    half = floor (numel (T) / 2);
    run_object (c, T(1:half), Y(1:half, :));
    c.reset ();
    check (isequaln (run_object (c, T, Y), want), ...
           sprintf ('%s (case %d, input %d): reset mid-run', kind, i, j));
  end
end

% Without the reset the mid-run check above fails for a controller with a state: the half run
% (ending near V = 1e3) leaves the window maximum, observer or integrator of its end, so the
% whole run after it (later in time) gives other outputs.
half = floor (numel (T2) / 2);
for i = [1 2 3 8 9]
  p = cases{i, 2};
  p.step = h;
  U = dhosmc_control (cases{i, 1}, p, T2, Y2);
  p.n = 3;
  c = dhosmc_controller (cases{i, 1}, p);
  run_object (c, T2(1:half), Y2(1:half, :));
  later = run_object (c, T2 + T2(half) + h, Y2);
  check (! isequaln (later, [U.u, U.V, U.psi]), sprintf ('%s (case %d): state kept without reset', ...
                                                        cases{i, 1}, i));
end

% Properties: the values given, read-only; [] where the kind has no such parameter.
c = dhosmc_controller ('delayed-hosmc', struct ('design', D, 'chi', 1.1, 'eta', 0.1, ...
                                                'step', h, 'psi_min', 1e-3));
check (strcmp (c.kind, 'delayed-hosmc') && c.order == 3 && c.sampling_step == h && ...
       isequal (c.K, D.K) && isequal (c.P, D.P) && c.chi == 1.1 && c.eta == 0.1 && ...
       c.psi_min == 1e-3 && c.u_max == Inf && isempty (c.v_min) && ! c.observer && ...
       strcmp (c.on_nonfinite, 'hold'), 'delayed-hosmc: properties are the values given');
check (c.window_length == round (0.1 / h) + 1, ...
       sprintf ('delayed-hosmc: window_length = eta/h + 1 = %d', c.window_length));
for f = {'chi', 'eta', 'K', 'window_length', 'order', 'kind', 'on_nonfinite'}
  m = error_of (@() set_property (c, f{1}));
  check (! isempty (strfind (m, 'cannot be set')) && c.chi == 1.1, ...
         sprintf ('delayed-hosmc: %s is read-only', f{1}));
end
c = dhosmc_controller ('hosmc', struct ('K', D.K, 'P', D.P, 'v_min', 0.2, 'v_max', 7, ...
                                        'u_max', 30, 'on_nonfinite', 'zero'));
check (strcmp (c.kind, 'hosmc') && isequal (c.K, D.K) && c.v_min == 0.2 && c.v_max == 7 && ...
       c.u_max == 30 && isempty (c.chi) && isempty (c.window_length) && ...
       strcmp (c.on_nonfinite, 'zero'), 'hosmc: properties');
c = dhosmc_controller ('delayed-hosmc', struct ('design', D, 'eta', 0.04, 'step', 1e-3, ...
                                                'observer', lev));
check (c.observer && c.window_length == 41 && strcmp (c.kind, 'delayed-hosmc'), ...
       'delayed-hosmc with an observer: window_length 41 for eta = 0.04, h = 1e-3');
c = dhosmc_controller ('super-twisting', struct ('c', [1 1], 'k1', 3, 'k2', 5, 'step', 1e-3));
check (c.order == 2 && isempty (c.K) && isempty (c.chi) && isempty (c.on_nonfinite), ...
       'super-twisting: order from c');
check (c.step (0, [1 0]) == -3, 'super-twisting: u = -k1 |sigma|^(1/2) sign(sigma)');

% Bad parameters: every case of the controller table is accepted or refused with its message,
% as by dhosmc_control and the scenario reader.
C = dhosmc_mex ('controller_parameter_cases');
failed = table_case_failures (C, @case_message, true);
check (isempty (failed) && numel (C) > 100, sprintf ('dhosmc_controller: %d table cases', ...
                                                     numel (C)));

% Bad samples and ids.
c = dhosmc_controller ('delayed-hosmc', struct ('design', D, 'step', h));
m = error_of (@() c.step (0, [1 2]));
check (! isempty (strfind (m, 'y must be a vector of n = 3 numbers, got 1 x 2')), 'step: wrong y');
lin = dhosmc_controller ('linear', struct ('K', D.K));
m = error_of (@() lin.step (0, [1 NaN 0]));
check (! isempty (strfind (m, 'y must be a finite number')), 'step: NaN in y of a linear law');
m = error_of (@() c.step (Inf, [1 0 0]));
check (! isempty (strfind (m, 't must be a finite number')), 'step: t = Inf');
m = error_of (@() dhosmc_mex ('controller_step', 12345, 0, [1 0 0]));
check (! isempty (strfind (m, 'id 12345 is not a live dhosmc_controller')), 'step: unknown id');
m = error_of (@() dhosmc_controller ('hosmc', struct ('n', 4, 'design', D)));
check (! isempty (strfind (m, 'order n = 3 does not match the expected order 4')), ...
       'design: order checked against n');

% The design struct goes through the design file's checks (then use_design, as in the CLI).
bad = D;
bad.P(1, 2) = bad.P(1, 2) + 1;
m = error_of (@() dhosmc_controller ('hosmc', struct ('design', bad)));
check (strncmp (m, 'dhosmc:InputError', 17) && ...
       ! isempty (strfind (m, 'design struct: "P" is not symmetric')), ...
       'design: an asymmetric P is refused');
m = error_of (@() dhosmc_controller ('hosmc', struct ('design', rmfield (D, 'kind'))));
check (! isempty (strfind (m, 'design must have the field kind')), 'design: kind required');
bad = D;
bad.K = [1 2];
m = error_of (@() dhosmc_control ('hosmc', struct ('design', bad), 0, [1 0 0]));
check (! isempty (strfind (m, 'design struct: "K" must be an array of 3 numbers')), ...
       'design: a K of the wrong length is refused');
p = struct ('chi', 1.1, 'eta', 0.1, 'step', h, 'design', D);
from_struct = dhosmc_control ('delayed-hosmc', p, T1, Y1);
p = rmfield (p, 'design');
p.K = D.K;
p.P = D.P;
check (isequal (from_struct, dhosmc_control ('delayed-hosmc', p, T1, Y1)), ...
       'design: a struct gives the outputs of its K and P given inline, bit for bit');
cli = getenv ('DHOSMC_CLI');
if ! isempty (cli)
  file = [tempname() '.json'];
  [st, txt] = system (sprintf ('"%s" design homogeneous --order 3 --rho 2 --out "%s"', cli, file));
  check (st == 0, 'the CLI writes the design file');
  p = struct ('chi', 1.1, 'eta', 0.1, 'step', h);
  p.design = file;
  from_file = dhosmc_control ('delayed-hosmc', p, T1, Y1);
  p.design = D;
  from_struct = dhosmc_control ('delayed-hosmc', p, T1, Y1);
  check (isequal (from_file, from_struct), 'design: a struct and its file give the same outputs');
  delete (file);
end

% The MEX file holds the controllers; clearing the last copy frees one.
clear c;
n0 = dhosmc_mex ('controller_count');
a = dhosmc_controller ('linear', struct ('K', [-1 -2]));
b = dhosmc_controller ('linear', struct ('K', [-1 -2]));
a2 = a;
check (dhosmc_mex ('controller_count') == n0 + 2, 'two controllers held');
clear a;
check (dhosmc_mex ('controller_count') == n0 + 2 && a2.step (0, [1 1]) == -3, ...
       'a copy keeps it alive');
clear a2 b;
check (dhosmc_mex ('controller_count') == n0, 'freed when the last copy is cleared');
m = error_of (@() dhosmc_mex ('controller_reset', 1));
check (! isempty (strfind (m, 'is not a live dhosmc_controller')), 'a freed id is refused');
% The sample rules' status (kernel.h): 0 normal, 1 a time not after the last (u held), 8 a gap.
c = dhosmc_controller ('delayed-hosmc', struct ('design', D, 'chi', 1.1, 'eta', 0.1, 'step', h));
[u0, ~, ~, s0] = c.step (0, [0.1 1 3]);
[u1, ~, ~, s1] = c.step (0, [0.2 1 3]);
[~, ~, ~, s2] = c.step (4 * h, [0.1 1 3]);
check (s0 == 0 && s1 == 1 && u1 == u0 && s2 == 8, 'step status: normal, rejected time, gap');
% A lost measurement (NaN or inf in y) of an ILF law: status 2, u the last u (on_nonfinite =
% 'hold', the default) or 0 ('zero'), never NaN; the window is not fed, so the delayed law's next
% sample is a gap (8) and both rules agree on it.
for kind = {'delayed-hosmc', 'hosmc'}
  p = struct ('design', D, 'step', h);
  if strcmp (kind{1}, 'hosmc')
    p.v_min = 0.1;
  end
  hold_c = dhosmc_controller (kind{1}, p);
  p.on_nonfinite = 'zero';
  zero_c = dhosmc_controller (kind{1}, p);
  ok = strcmp (hold_c.on_nonfinite, 'hold') && strcmp (zero_c.on_nonfinite, 'zero');
  y = [0.1 1 3];
  for k = 0:9
    ok = ok && hold_c.step (k * h, y) == zero_c.step (k * h, y);
    y = 0.97 * y;
  end
  last = hold_c.step (10 * h, y);
  zero_c.step (10 * h, y);
  [uh, ~, ~, sh] = hold_c.step (11 * h, [y(1) NaN y(3)]);
  [uz, ~, ~, sz] = zero_c.step (11 * h, [y(1) NaN y(3)]);
  [uh2, ~, ~, sh2] = hold_c.step (12 * h, [y(1:2) -Inf]);
  [uz2, ~, ~, sz2] = zero_c.step (12 * h, [y(1:2) -Inf]);
  [un, ~, ~, sn] = hold_c.step (13 * h, y);
  [un2, ~, ~, sn2] = zero_c.step (13 * h, y);
  ok = ok && last != 0 && uh == last && uz == 0 && uh2 == last && uz2 == 0 && ...
       all ([sh sz] == 2) && all (bitand ([sh2 sz2], 2) == 2) && sh2 == sz2 && un == un2 && isfinite (un) && sn == sn2;
  if strcmp (kind{1}, 'delayed-hosmc')
    ok = ok && sn == 8;
  end
  check (ok, sprintf ('%s: a lost measurement holds u or gives 0, flagged 2', kind{1}));
end
clear c hold_c zero_c;
printf ('all dhosmc_controller tests passed\n');
