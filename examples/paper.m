% Fig. 3 of the paper from Octave (or MATLAB): the controls of both controllers with -d(t).
% Run from the repository (after scripts/build.sh):
%   octave-cli --no-gui --path build/octave examples/paper.m [OUT.png]
% Writes paper-controls-octave.png (needs a graphics toolkit; octave-cli uses gnuplot).
args = argv ();
out = 'paper-controls-octave.png';
if numel (args) >= 1
  out = args{1};
end
here = fileparts (mfilename ('fullpath'));
R = dhosmc_simulate (fullfile (here, 'paper.toml'));
printf ('%s', R.table);
h = figure ('visible', 'off');
hold on;
for c = R.controllers
  plot (c.t, c.u, 'linewidth', 0.5);
end
plot (R.controllers(1).t, -R.controllers(1).d, 'k', 'linewidth', 1.5);
legend ({R.controllers.name, '-d(t)'});
xlabel ('t');
ylabel ('u');
title ('Fig. 3: controls and -d(t)');
grid on;
print (h, out, '-dpng');
printf ('wrote %s\n', out);
