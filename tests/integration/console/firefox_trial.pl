#!/usr/bin/perl
# firefox_trial.pl URL OUTDIR — the console's page in headless Firefox
# (firefox-esr driven over Marionette by Debian's libfirefox-marionette-perl;
# Debian ships no geckodriver for Selenium). Loads the page, checks the
# buttons against Fig. 3.6 in Idle, starts a trial, sees Non-Resisting then
# Resisting and the force plot move, stops it, sees the trial's CSV link,
# and writes screenshots to OUTDIR. Prints "ok: ..." lines; dies (exit
# non-zero) with the reason on the first failure.
use strict;
use warnings;
use Firefox::Marionette();
use File::Copy qw(copy);
use Time::HiRes qw(sleep time);

my ($url, $out) = @ARGV;
die "usage: firefox_trial.pl URL OUTDIR\n" unless defined $out;

my $ff = Firefox::Marionette->new(width => 1280, height => 800);
my $js = sub { $ff->script("return $_[0];") };

sub wait_for {
  my ($fn, $timeout_s, $what) = @_;
  my $t_end = time + $timeout_s;
  while (time < $t_end) {
    my $v = $fn->();
    return $v if $v;
    sleep 0.05;
  }
  die "timed out after $timeout_s s waiting for $what\n";
}

$ff->go($url);
die "title is '" . $ff->title . "', not 'GPT console'\n" unless $ff->title eq 'GPT console';
wait_for(sub { ($js->('document.body.dataset.state') // '') eq 'Idle' }, 20, 'the page to show Idle');
my $start = $ff->find_id('btn-start');
my $stop = $ff->find_id('btn-stop');
wait_for(sub { $start->is_enabled }, 5, 'Start to be enabled in Idle');
die "Stop is enabled in Idle (Fig. 3.6 allows no Stop there)\n" if $stop->is_enabled;
die "Manual Reel Stop is enabled in Idle\n" if $ff->find_id('btn-manual-stop')->is_enabled;
print "ok: Idle, Start enabled, Stop disabled\n";

my $subject = $ff->find_id('subject');
$subject->clear;
$subject->type('8');
$start->click;
wait_for(sub { $ff->find_id('result')->text =~ /Start: accepted/ }, 10, 'Start accepted on the page');
wait_for(sub {
  my $seen = $js->('window.gptConsole.statesSeen') // [];
  my ($nr) = grep { $seen->[$_] eq 'NonResisting' } 0 .. $#$seen;
  defined $nr && grep { $_ eq 'Resisting' } @$seen[$nr .. $#$seen];
}, 30, 'the page to show Non-Resisting, then Resisting');
print "ok: Non-Resisting then Resisting\n";
wait_for(sub { $stop->is_enabled }, 5, 'Stop to be enabled while walking');
die "Start is enabled while walking\n" if $start->is_enabled;

my $t0 = $js->('window.gptConsole.plotLastT');
wait_for(sub { $js->('window.gptConsole.plotMax')->[0] > 50 }, 10, 'the intended force to reach 56 N on the plot');
wait_for(sub { $js->('window.gptConsole.plotMax')->[1] > 10 }, 10, 'the measured force to rise on the plot');
wait_for(sub { $js->('window.gptConsole.plotLastT') > $t0 + 1.0 }, 10, 'the plot to scroll by 1 s of daemon time');
die "subject shown is not 8\n" unless $ff->find_id('subject-now')->text eq '8';
print "ok: the force plot moves\n";
my $w = $js->('window.innerWidth');
copy($ff->selfie->filename, "$out/console-firefox-running.png") or die "screenshot: $!\n";

$stop->click;
wait_for(sub { ($js->('document.body.dataset.state') // '') eq 'Idle' }, 10, 'Idle after Stop');
my $name = wait_for(sub {
  $ff->script('const a = document.querySelector("#trials a.dl-csv"); return a ? a.getAttribute("download") : null;')
}, 15, "the trial's CSV link in the list");
die "CSV link names '$name'\n" unless $name =~ /^trial-\d+\.csv$/;
copy($ff->selfie->filename, "$out/console-firefox-after-stop.png") or die "screenshot: $!\n";
print "ok: trial listed as $name (viewport width $w)\n";
print "csv: $name\n";
$ff->quit;
