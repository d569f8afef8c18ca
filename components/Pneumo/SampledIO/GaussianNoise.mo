within Pneumo.SampledIO;
block GaussianNoise "Sampled additive white Gaussian noise, reproducible from a seed: y = u + sigma n_k"
  /* n_k comes from the minimal standard generator of Park and Miller
     (x_k = 16807 x_k-1 mod (2^31 - 1), exact in double precision since
     16807 x < 2^53), two draws a sample, turned into one standard normal
     number by the Box-Muller transform n = sqrt(-2 ln a) cos(2 pi b) with
     a = x_2k-1 / m and b = x_2k / m (a is never 0). The same seed gives the
     same sequence on every run and every machine. */
  extends Pneumo.SampledIO.PartialSampledBlock;
  parameter Real sigma(min = 0) = 0 "Standard deviation of the noise, in the unit of u; 0: no noise";
  parameter Real seed(min = 1, max = 2147483646) = 1 "Seed of the generator, a whole number from 1 to 2^31 - 2";
  constant Real m = 2147483647 "Modulus of the generator, 2^31 - 1";
  constant Real a = 16807 "Multiplier of the generator, 7^5";
  discrete Real x(start = seed) "State of the generator after the sample's second draw";
  discrete Real x1(start = seed) "The sample's first draw";
  discrete Real n(start = 0) "The sample's standard normal number";
equation
  when sample(t0, Ts) then
    x1 = mod(a*pre(x), m);
    x = mod(a*x1, m);
    n = sqrt(-2*log(x1/m))*cos(2*Pneumo.Constants.pi*x/m);
    y = u + sigma*n;
  end when;
end GaussianNoise;
